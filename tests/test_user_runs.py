"""A user's run of the app leaves the repository's committed results alone.

Only a run with ``paths.publish=true`` (every app command of dvc.yaml) writes ``paper_figures/``
and exports into ``models/``; any other run writes its figures and metrics to
``<paths.outputs>/figures`` and keeps its model in ``<paths.outputs>/<name>/model``. A profile
never publishes, even when the dvc.yaml command it reuses says ``paths.publish=true``.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys

import pytest
import yaml
from hydra import compose, initialize_config_dir

from zubov_exp.app.context import Context
from zubov_exp.config import ConfigError, register, validate
from zubov_exp.paths import CONF_DIR, REPO_ROOT
from zubov_exp.systems.registry import build_system

register()

COMMITTED = ("paper_figures", "models")
#: vdp_nn as one small regressor, generate and train only: enough to reach the export
TINY_TRAINING = ["data.n_traj=60", "data.n_traj_train=60", "data.boundary_pairs=0",
                 "data.calib=false", "model.kind=regressor", "trainer=tiny",
                 "trainer.max_epochs=2", "trainer.lbfgs_steps=0", "stages=[generate,train]"]


def committed_state() -> tuple[str, dict]:
    """``git status`` of the committed result folders and every file's (size, mtime) there:
    a file rewritten with the same bytes changes the second."""
    status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all", "--",
                             *COMMITTED, "dvc.lock"], cwd=REPO_ROOT, capture_output=True,
                            text=True, check=True).stdout
    files = {}
    for folder in COMMITTED:
        for p in (REPO_ROOT / folder).rglob("*"):
            if p.is_file():
                st = p.stat()
                files[str(p.relative_to(REPO_ROOT))] = (st.st_size, st.st_mtime_ns)
    return status, files


def assert_untouched(before: tuple[str, dict]) -> None:
    status, files = committed_state()
    assert status == before[0], f"git status of {COMMITTED} changed:\n{status}"
    changed = sorted(set(files.items()) ^ set(before[1].items()))
    assert not changed, f"files under {COMMITTED} written: {changed[:5]}"


def _compose(*overrides: str):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


def _context(cfg) -> Context:
    return Context(validate(cfg), build_system(cfg.system))


def test_the_readme_example_writes_only_under_its_outputs_folder(tmp_path):
    """``python -m zubov_exp +experiment=vdp`` (smaller), as a user types it: figures and
    metrics under ``<paths.outputs>/figures``, nothing under paper_figures/ or models/."""
    before = committed_state()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.run([sys.executable, "-m", "zubov_exp", "+experiment=vdp", "sampler.n=150",
                        "levelcurves.n=21", "progress=false", f"paths.outputs={tmp_path}"],
                       cwd=REPO_ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    assert_untouched(before)
    figures = tmp_path / "figures"
    for stem in ("tanh", "vdp_ivalues", "vdp_levelcurves"):
        assert (figures / f"{stem}.png").stat().st_size > 1000, stem
    for stage in ("ivalues", "levelcurves"):
        assert json.loads((figures / "metrics" / "vdp" / f"{stage}.json").read_text())
    assert json.loads((figures / "metrics/vdp/ivalues.json").read_text())["n_samples"] == 150
    assert (tmp_path / "mlflow.db").is_file()  # the MLflow store stays in the outputs folder


# The training runs below move paths.root (where paper_figures/ and models/ are taken to be)
# to tmp_path, so that a broken rule overwrites a scratch copy, not the shipped model; the
# rule is the same for any root (the README example above runs on the real one).

def test_a_training_run_keeps_its_model_and_says_why(tmp_path, caplog):
    """vdp_nn's ``evaluate.export: models/vdp`` is not applied without paths.publish=true."""
    from zubov_exp.app import run

    before = committed_state()
    cfg = _compose("+experiment=vdp_nn", f"paths.root={tmp_path}", f"paths.outputs={tmp_path}/o",
                   "tracking.enabled=false", "progress=false", *TINY_TRAINING)
    assert cfg.evaluate.export == "models/vdp"
    with caplog.at_level("INFO", logger="zubov_exp.app.learning"):
        out = run(cfg)
    assert_untouched(before)
    assert not (tmp_path / "models").exists() and not (tmp_path / "paper_figures").exists()
    assert "exported_to" not in out["train"]
    assert (tmp_path / "o" / "vdp" / "model" / "model.pt").is_file()
    assert (tmp_path / "o" / "figures" / "metrics" / "vdp" / "train.json").is_file()
    line = next(r.getMessage() for r in caplog.records if "not exported" in r.getMessage())
    assert str(tmp_path / "o" / "vdp" / "model") in line and "paths.publish=true" in line


def test_publish_with_a_profile_still_writes_nothing_committed(tmp_path, caplog):
    """What experiments/small/run.py runs (the dvc.yaml command, which says
    paths.publish=true, and the app adds +profile=small), with the profile's own guards taken away
    (export back to models/vdp, paths.figures back to null): still nothing committed."""
    from zubov_exp.app import run

    before = committed_state()
    cfg = _compose("+experiment=vdp_nn", "+profile=small", "paths.publish=true",
                   f"paths.root={tmp_path}", f"paths.outputs={tmp_path}/o", "paths.figures=null",
                   "evaluate.export=models/vdp", "tracking.enabled=false", "progress=false",
                   *TINY_TRAINING)
    with caplog.at_level("INFO", logger="zubov_exp.app"):
        out = run(cfg)
    assert_untouched(before)
    assert not (tmp_path / "models").exists() and not (tmp_path / "paper_figures").exists()
    assert "exported_to" not in out["train"]
    assert (tmp_path / "o" / "figures" / "metrics" / "vdp" / "train.json").is_file()
    messages = " ".join(r.getMessage() for r in caplog.records)
    assert "a profile never publishes" in messages


def test_publishing_writes_paper_figures_and_exports(tmp_path):
    """``paths.publish=true`` is the dvc stages' behaviour: figures in ``<root>/paper_figures``
    and the model copied to ``<root>/<evaluate.export>`` (root moved to tmp_path here)."""
    from zubov_exp.app import run

    cfg = _compose("+experiment=vdp_nn", "paths.publish=true", f"paths.root={tmp_path}",
                   f"paths.outputs={tmp_path}/outputs", "tracking.enabled=false",
                   "progress=false", *TINY_TRAINING)
    out = run(cfg)
    assert out["train"]["exported_to"] == "models/vdp"
    assert (tmp_path / "models" / "vdp" / "model.pt").is_file()
    assert (tmp_path / "paper_figures" / "metrics" / "vdp" / "train.json").is_file()
    assert not (tmp_path / "outputs" / "figures").exists()


def test_figures_folder_rule(tmp_path):
    user = _context(_compose("+experiment=vdp", f"paths.outputs={tmp_path}"))
    assert not user.publish and user.figures == tmp_path / "figures"
    dvc = _context(_compose("+experiment=vdp", "paths.publish=true"))
    assert dvc.publish and dvc.figures == REPO_ROOT / "paper_figures"
    named = _context(_compose("+experiment=vdp", f"paths.figures={tmp_path}/f"))
    assert named.figures == tmp_path / "f"
    small = _context(_compose("+experiment=vdp", "+profile=small", "paths.publish=true"))
    assert not small.publish and small.figures == REPO_ROOT / "outputs/small/paper_figures"


@pytest.mark.parametrize("extra, msg", [
    ([], r"paths.figures=.*/paper_figures/vdp lies in the committed paper_figures/, which only "
         r"a publishing run writes \(paths.publish=true, the dvc.yaml stages\); name a folder"),
    (["+profile=small", "paths.publish=true"], r"the dvc.yaml stages; never a profile\)"),
])
def test_naming_a_committed_folder_without_publishing_is_refused(extra, msg):
    cfg = _compose("+experiment=vdp", f"paths.figures={REPO_ROOT}/paper_figures/vdp", *extra)
    with pytest.raises(ConfigError, match=msg):
        _context(cfg)


def _app_commands():
    stages = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"]
    for name, st in stages.items():
        for c in st["cmd"] if isinstance(st["cmd"], list) else [st["cmd"]]:
            if shlex.split(c)[1:3] == ["-m", "zubov_exp"]:
                yield name, c


def _single_run(argv: list[str]) -> list[str]:
    """One member of a command's sweep (first values), without -m and Hydra's own keys."""
    out = []
    for a in argv:
        if a in ("-m", "--multirun") or a.startswith("hydra"):
            continue
        key, _, val = a.partition("=")
        out.append(f"{key}={val.split(',')[0]}" if "," in val and not val.startswith("[") else a)
    return out


@pytest.mark.parametrize("stage,cmd", list(_app_commands()), ids=lambda v: str(v)[:40])
def test_dvc_stages_publish_and_their_small_form_does_not(stage, cmd, monkeypatch):
    from zubov_exp.profile import ENV, hydra_overrides

    argv = shlex.split(cmd)[3:]
    assert "paths.publish=true" in argv, f"stage {stage}: its app command must publish: {cmd}"
    full = _context(_compose(*_single_run(argv)))
    assert full.publish and full.figures == REPO_ROOT / "paper_figures", stage
    monkeypatch.setenv(ENV, "small")  # what experiments/small/run.py sets: the app's own rule
    small_argv = hydra_overrides(argv)
    ctx = _context(_compose(*_single_run(small_argv)))
    assert not ctx.publish, stage
    assert ctx.cfg.paths.published_folder(ctx.figures) is None, (stage, ctx.figures)
