"""The `small` profile (experiments/small/run.py + conf/profile/small.yaml) covers every
dvc.yaml stage and never writes where the committed results live."""

from __future__ import annotations

import shlex

import pytest
import yaml
from hydra import compose, initialize_config_dir

from zubov_exp.config import register, validate
from zubov_exp.paths import CONF_DIR, REPO_ROOT
from zubov_exp.tracking import artifact_root, store_uri


def stage_commands():
    stages = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"]
    for name, st in stages.items():
        cmds = st["cmd"] if isinstance(st["cmd"], list) else [st["cmd"]]
        for c in cmds:
            yield name, c


@pytest.mark.parametrize("stage,cmd", list(stage_commands()), ids=lambda v: str(v)[:40])
def test_every_stage_command_has_a_small_form(small, stage, cmd):
    argv = small.small_command(cmd)
    if argv is None:  # a study of the shipped model: not in the small profile
        assert "-m zubov_exp.studies." in cmd
        return
    text = shlex.join(argv)
    assert "paper_figures/" not in text.replace("outputs/small/paper_figures", ""), text
    if shlex.split(cmd)[1:3] == ["-m", "zubov_exp"]:
        i = next(j for j, a in enumerate(argv) if a.startswith("+experiment="))
        assert argv[i + 1] == "+profile=small"
        before = {a.partition("=")[0]: a.partition("=")[2] for a in shlex.split(cmd) if "=" in a}
        after = {a.partition("=")[0]: a.partition("=")[2] for a in argv if "=" in a}
        for key, val in before.items():
            if "," in val and not val.startswith("["):  # a sweep: fewer values, never more
                assert 1 <= len(after[key].split(",")) <= min(3, len(val.split(",")))


def test_sweeps_are_thinned_and_scaled(small):
    out = small.small_app_command(["-m", "+experiment=ablation_data", "data.n_traj_train=750,1500,3000,6000,12000"])
    assert out == ["-m", "+experiment=ablation_data", "+profile=small", "data.n_traj_train=75,300,1200"]
    grid = small.small_app_command(["-m", "+experiment=ablation_size", "network.depth=2,4,8,16",
                                    "network.width=10,20,40,80"])
    assert grid[-2:] == ["network.depth=2,16", "network.width=10,80"]
    with pytest.raises(SystemExit, match="no \\+experiment"):
        small.small_app_command(["zubov.M=3"])
    with pytest.raises(SystemExit, match="unknown command"):
        small.small_command("make everything")


def test_certificates_are_shrunk_and_written_to_outputs_small(small):
    out = small.small_command(".venv/bin/python -m zubov_exp.certify --model models/vdp --system vdp "
                              "--kind statistical --n 20000 --out paper_figures/metrics/vdp/c.json "
                              "--figure paper_figures/vdp_c.png")
    opts = dict(zip(out[3::2], out[4::2]))
    assert opts["--n"] == "400" and opts["--model"] == "models/vdp"
    assert opts["--out"] == str(small.FIGS / "metrics/vdp/c.json")
    assert opts["--figure"] == str(small.FIGS / "vdp_c.png")
    formal = small.small_command(".venv/bin/python -m zubov_exp.certify --model models/vdp --system vdp "
                                 "--kind formal --out paper_figures/metrics/vdp/f.json")
    assert formal[-2:] == ["--min-width", "0.02"] and "--n" not in formal
    assert formal[formal.index("--out") + 1] == str(small.FIGS / "metrics/vdp/f.json")


def test_unknown_stage_is_named(small):
    with pytest.raises(SystemExit, match="nostage"):
        small.main(["nostage"])


@pytest.mark.parametrize("experiment", sorted(p.stem for p in (CONF_DIR / "experiment").glob("*.yaml")))
def test_profile_shrinks_every_experiment_into_outputs_small(experiment):
    register()
    with initialize_config_dir(str(CONF_DIR), version_base=None):
        full = compose("config", overrides=[f"+experiment={experiment}"])
        cfg = compose("config", overrides=[f"+experiment={experiment}", "+profile=small"])
    assert cfg.paths.figures.endswith("outputs/small/paper_figures")
    assert cfg.paths.outputs.endswith("outputs/small")
    store = store_uri(cfg)
    assert store.endswith("outputs/small/mlflow.db"), store
    assert str(artifact_root(store)).endswith("outputs/small/mlartifacts")
    assert cfg.evaluate.export is None
    assert cfg.profile == "small"
    assert cfg.sampler.n <= min(full.sampler.n, 400)
    assert cfg.data.n_traj <= 300 and cfg.trainer.max_epochs <= 4
    pairs = validate(cfg).data.n_boundary_pairs
    assert (cfg.data.n_traj_train or 0) <= 400 and pairs <= 40
    assert (pairs == 0) == (full.data.boundary_pairs == 0)  # the profile adds no bisection
    assert cfg.levelcurves.n <= 61


@pytest.mark.parametrize("stage,cmd", [sc for sc in stage_commands() if shlex.split(sc[1])[1:3] == ["-m", "zubov_exp"]],
                         ids=lambda v: str(v)[:40])
def test_run_py_adds_nothing_but_the_profile(small, stage, cmd):
    """Sizes come from the profile alone: the small command is the stage's, plus +profile=small,
    with sweeps thinned (and the data-size sweep scaled)."""
    before = shlex.split(cmd)[3:]
    after = small.small_command(cmd)[3:]
    new = [a for a in after if a not in before]
    assert new[0] == "+profile=small"
    assert all("," in a.partition("=")[2] or a.startswith("data.n_traj_train=") for a in new[1:]), new


def test_dry_run_prints_the_commands_and_a_count_only(small, capsys, monkeypatch, tmp_path):
    """--dry-run: each command (and each skipped one) and one final count; no "done in 0 s"
    lines for stages that never ran, no timing, nothing made on disk."""
    monkeypatch.setattr(small, "FIGS", tmp_path / "figs")
    stages = ["vdp", "ablation_alpha", "study_threshold"]  # 1 command, 2 commands, 1 skipped
    assert small.main(["--dry-run", *stages]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert not any("done in" in line or " s;" in line for line in lines), lines
    runs = [line for line in lines[:-1] if "skipped in the small profile" not in line]
    assert [line.partition(":")[0] for line in runs] == ["[1/3] vdp", "[2/3] ablation_alpha", "[2/3] ablation_alpha"]
    assert "+experiment=vdp +profile=small" in runs[0]
    assert len(lines) == 5 and "[3/3] study_threshold: skipped" in lines[3]
    assert lines[-1] == "small profile, dry run: 3 commands of 3 stages, none run"
    assert not (tmp_path / "figs").exists()


def test_no_small_command_writes_beside_a_shipped_model(small):
    """certify_vdp_formal's --attach writes models/vdp.certificate.json: the small profile's
    coarse proof must not (make run left it modified in a fresh clone)."""
    stages = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"]
    cmd = stages["certify_vdp_formal"]["cmd"]
    assert "--attach" in cmd
    argv = small.small_command(cmd)
    assert argv is not None and "--attach" not in argv and "--min-width" in argv
    for name, st in stages.items():
        cmds = st["cmd"] if isinstance(st["cmd"], list) else [st["cmd"]]
        for c in cmds:
            run = small.small_command(c)
            assert run is None or not any(a in small.PUBLISHING for a in run), (name, run)
