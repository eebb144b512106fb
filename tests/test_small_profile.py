"""The `small` profile (experiments/small/run.py + zubov_exp.profile + conf/profile/small.yaml)
covers every dvc.yaml stage, runs its commands as they are written and never writes where the
committed results live."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir

from zubov_exp import profile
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
def test_run_py_runs_every_stage_command_verbatim(small, stage, cmd):
    """No rewriting: what run.py runs is the command's words as dvc.yaml has them (the
    commands make themselves small, zubov_exp.profile); only the studies of shipped models
    are left out."""
    argv = small.small_command(cmd)
    if argv is None:
        assert shlex.split(cmd)[2] in profile.NO_SMALL_FORM, cmd
        return
    assert argv == shlex.split(cmd)


@pytest.mark.parametrize("stage,cmd", list(stage_commands()), ids=lambda v: str(v)[:40])
def test_stage_commands_are_simple_commands(stage, cmd):
    """run.py runs a command without a shell: dvc.yaml's commands have no pipes, redirections,
    command lists or unquoted globs (``zubov-exp clean`` globs its quoted pattern itself)."""
    lexer = shlex.shlex(cmd, posix=True, punctuation_chars=True)
    lexer.whitespace_split = True
    tokens = list(lexer)
    assert not any(t and set(t) <= set("|&;<>()") for t in tokens), cmd
    unquoted = [t for t in shlex.split(cmd, posix=False) if not t.startswith(("'", '"'))]
    assert not any(c in t for t in unquoted for c in "*?$`~"), cmd


def test_the_stage_command_runs_with_the_profile_variable(small, tmp_path):
    probe = tmp_path / "env.txt"
    code = f"import os, pathlib; pathlib.Path({str(probe)!r}).write_text(os.environ[{profile.ENV!r}])"
    assert small.run_command([sys.executable, "-c", code]) == 0
    assert probe.read_text() == "small"


def test_run_py_has_no_command_rewriting_left(small):
    """The old rewriting (sizes, sweeps, paths, options per module) lives in the commands."""
    for name in ("small_app_command", "shrink_options", "SHRINK", "SUMMARIES", "ADD", "PUBLISHING",
                 "SCALE", "thin"):
        assert not hasattr(small, name), name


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
    commands = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"]
    expected = [commands["vdp"]["cmd"], *commands["ablation_alpha"]["cmd"]]
    assert [line.partition(": ")[2] for line in runs] == expected  # dvc.yaml's, verbatim
    assert len(lines) == 5 and "[3/3] study_threshold: skipped" in lines[3]
    assert lines[-1] == "small profile, dry run: 3 commands of 3 stages, none run"
    assert not (tmp_path / "figs").exists()


def test_no_small_command_writes_beside_a_shipped_model(monkeypatch):
    """certify_vdp_formal's --attach writes models/vdp.certificate.json: its small form must not
    (make run left it modified in a fresh clone), and its proof is the coarse one."""
    from zubov_exp.certify.__main__ import small_profile

    stages = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"]
    argv = shlex.split(stages["certify_vdp_formal"]["cmd"])
    assert "--attach" in argv
    args = argparse.Namespace(**dict(zip(["out", "figure", "model", "n", "min_width", "attach"],
                                         [argv[argv.index("--out") + 1], argv[argv.index("--figure") + 1],
                                          "models/vdp", 20000, None, True])))
    monkeypatch.setenv(profile.ENV, "small")
    small_profile(args)
    assert not args.attach and args.min_width >= profile.CERTIFY_MIN_WIDTH
    for path in (args.out, args.figure):
        assert Path(path).resolve().is_relative_to(REPO_ROOT / "outputs/small/paper_figures"), path


@pytest.mark.parametrize("small_run", [True, False], ids=["small", "full"])
def test_a_failed_proof_fails_the_full_stage_only(monkeypatch, tmp_path, capsys, small_run):
    """make run stopped at certify_vdp_mu3_formal: the toy-sized model's proof did not close
    and the command exited 2. In the small profile a failed proof says so and exits 0 (nothing
    written); the full stage still exits 2, and bad input fails in both."""
    import zubov_exp.certify as certify_pkg
    from zubov_exp.certify.__main__ import main

    def no_proof(*args, **kwargs):
        raise certify_pkg.CertificationError("the regressor's proof on D did not close")

    monkeypatch.setattr(certify_pkg, "certify_formal", no_proof)
    if small_run:
        monkeypatch.setenv(profile.ENV, "small")
    else:
        monkeypatch.delenv(profile.ENV, raising=False)
    out = tmp_path / "cert.json"
    argv = ["--model", str(REPO_ROOT / "models" / "vdp"), "--system", "vdp", "--kind", "formal",
            "--out", str(out)]
    assert main(argv) == (0 if small_run else 2)
    err = capsys.readouterr().err
    assert "proof on D did not close" in err
    assert ("small profile: no certificate" in err) == small_run
    assert not out.exists() and not profile.output_path(out).exists()
    # bad input is no toy-size matter
    assert main(["--model", str(tmp_path / "no_such_model"), "--system", "vdp", "--kind", "formal",
                 "--out", str(out)]) == 2
