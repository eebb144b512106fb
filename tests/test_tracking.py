"""MLflow tracking: store beside its artifacts, readable run names, sweeps as parent + children,
FAILED / KILLED endings, and the import of committed metrics folders."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from zubov_exp import tracking
from zubov_exp.paths import REPO_ROOT
from zubov_exp.tracking import artifact_root, run_name, sweep_keys, tracking_run


def _client(uri):
    from mlflow.tracking import MlflowClient

    return MlflowClient(uri)


def _runs(uri, experiment):
    client = _client(uri)
    exp = client.get_experiment_by_name(experiment)
    return client.search_runs([exp.experiment_id]) if exp else []


def test_run_names_show_the_experiment_and_the_values():
    assert run_name("vdp", ["+experiment=vdp", "zubov.M=100", "sampler.n=10000", "solver=scipy",
                            "paths.figures=/x", "tracking.uri=sqlite:///a.db"]) == \
        "vdp M=100 n=10000 solver=scipy"
    assert run_name("ablation_size", ["+experiment=ablation_size", "network.depth=4", "network.width=80",
                                      "+profile=small"], only=["network.depth", "network.width"]) == \
        "ablation_size depth=4 width=80"
    # the same last part twice: the full keys
    assert run_name("x", ["data.n_traj=3", "sampler.n_traj=4"]) == "x data.n_traj=3 sampler.n_traj=4"
    # an Optuna trial's float to 4 digits, the launcher and the sweep config hidden
    assert run_name("o", ["trainer.lr=0.0025850190407269496", "zubov.alpha=0.02", "hydra/launcher=joblib",
                          "+sweep=ne39_optuna", "network.width=80"]) == "o lr=0.002585 alpha=0.02 width=80"


def test_sweep_keys_come_from_hydra_grammar():
    assert sweep_keys(["-m", "+experiment=ablation_size", "network.depth=2,4", "network.width=10",
                       "zubov.M=range(1,3)"]) == ["network.depth", "zubov.M"]
    assert sweep_keys(["+experiment=vdp", "stages=[tanh,ivalues]"]) == []


def test_store_and_artifacts_live_under_the_output_root(app_cfg, tmp_path):
    cfg = app_cfg("tracking.uri=null", f"paths.outputs={tmp_path}/out")
    uri = tracking.store_uri(cfg)
    assert uri == f"sqlite:///{tmp_path}/out/mlflow.db"
    assert artifact_root(uri) == tmp_path / "out" / "mlartifacts"
    with tracking_run(cfg, ["+experiment=vdp", "zubov.M=150"]) as tr:
        tr.metrics({"ivalues.stable_fraction": 0.25, "flag": True})
    (run,) = _runs(uri, "vdp")
    assert run.info.run_name == "vdp M=150"
    assert run.info.status == "FINISHED"
    assert run.data.metrics == {"ivalues.stable_fraction": 0.25}
    assert run.data.params["zubov.M"] == "200.0"  # the composed value (the fixture's), not the name's
    assert Path(run.info.artifact_uri.removeprefix("file://")).is_relative_to(tmp_path / "out" / "mlartifacts")
    assert (tmp_path / "out" / "mlartifacts" / "vdp").is_dir()
    assert not (REPO_ROOT / "mlruns" / run.info.experiment_id / run.info.run_id).exists()


def test_failed_and_interrupted_runs_do_not_stay_running(app_cfg, tmp_path):
    cfg = app_cfg()
    for exc, tag in [(RuntimeError("boom"), "a=1"), (KeyboardInterrupt(), "a=2")]:
        with pytest.raises(type(exc)):
            with tracking_run(cfg, ["+experiment=vdp", tag]):
                raise exc
    status = {r.info.run_name: r.info.status for r in _runs(f"sqlite:///{tmp_path}/mlflow.db", "vdp")}
    assert status == {"vdp a=1": "FAILED", "vdp a=2": "KILLED"}


def _hydra_cfg(*overrides):
    """A run's full config as Hydra hands it to the app (with its ``hydra`` node)."""
    from hydra import compose, initialize_config_dir
    from hydra.types import RunMode
    from omegaconf import open_dict

    from zubov_exp.paths import CONF_DIR

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides), return_hydra_config=True)
    with open_dict(cfg.hydra):
        cfg.hydra.mode = RunMode.RUN
    return cfg


def test_a_run_is_named_and_filed_after_the_experiment_that_ran(tmp_path):
    """+experiment=ne39_ivalues has name: ne39 (it shares ne39's folders): its run is still
    "ne39_ivalues ..." in MLflow experiment ne39_ivalues, not a run "ne39" in experiment ne39."""
    from hydra.core.hydra_config import HydraConfig

    uri = f"sqlite:///{tmp_path}/mlflow.db"
    overrides = ["+experiment=ne39_ivalues", "sampler.n=10"]
    full = _hydra_cfg(*overrides, f"tracking.uri={uri}", f"paths.outputs={tmp_path}/o",
                      f"paths.figures={tmp_path}/f", "progress=false")
    assert full.name == "ne39"  # the premise: the data folder is ne39's
    HydraConfig.instance().set_config(full)
    try:
        with tracking_run(tracking.app_config(full), overrides):
            pass
    finally:
        HydraConfig.instance().cfg = None
    (run,) = _runs(uri, "ne39_ivalues")
    assert run.info.run_name == "ne39_ivalues n=10"
    assert _runs(uri, "ne39") == []


def test_the_mlflow_experiment_rule():
    assert tracking.experiment_name(_hydra_cfg("+experiment=ne39_ivalues")) == "ne39_ivalues"
    assert tracking.experiment_name(_hydra_cfg("+experiment=vdp_nn")) == "vdp_nn"  # name: vdp
    # a config's own tracking.experiment wins (a sweep's members, ne39 and ne39_recipe)
    assert tracking.experiment_name(_hydra_cfg("+experiment=ne39")) == "ne39_algorithm2"
    assert tracking.experiment_name(_hydra_cfg("+experiment=vdp", "tracking.experiment=mine")) == "mine"
    # no experiment config: the config's name (outside a Hydra job: too)
    assert tracking.experiment_name(_hydra_cfg()) == "default"
    assert tracking.experiment_name(tracking.app_config(_hydra_cfg("+experiment=ne39_ivalues"))) == "ne39"


@pytest.mark.slow
def test_sigterm_ends_the_run_killed(tmp_path):
    script = f"""
import os, signal, sys
sys.path.insert(0, {str(REPO_ROOT / 'tests')!r})
from hydra import compose, initialize_config_dir
from zubov_exp.config import register
from zubov_exp.paths import CONF_DIR
from zubov_exp.tracking import tracking_run
register()
with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
    cfg = compose("config", overrides=["+experiment=vdp", "tracking.uri=sqlite:///{tmp_path}/m.db"])
with tracking_run(cfg, ["+experiment=vdp"]):
    os.kill(os.getpid(), signal.SIGTERM)
"""
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=180)
    assert p.returncode != 0
    (run,) = _runs(f"sqlite:///{tmp_path}/m.db", "vdp")
    assert run.info.status == "KILLED"


def test_sweep_members_are_children_of_one_parent(app_cfg, tmp_path, monkeypatch):
    """Without SweepCallback (the fallback for the basic launcher): the members find their
    parent by this process's sweep id. With it: tests/test_sweeps.py."""
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    keys = ["network.depth", "network.width"]
    for num, (d, w) in enumerate([(2, 10), (2, 80), (16, 10)]):
        monkeypatch.setattr(tracking, "_hydra_job",
                            lambda n=num: {"num": n, "keys": keys, "id": "sweep-1", "parent": None})
        with tracking_run(app_cfg(), ["+experiment=ablation_size", f"network.depth={d}", f"network.width={w}",
                                      "+profile=small"]):
            pass
    monkeypatch.setattr(tracking, "_hydra_job", lambda: {"num": 0, "keys": keys, "id": "sweep-2", "parent": None})
    with tracking_run(app_cfg(), ["+experiment=ablation_size", "network.depth=4", "network.width=20"]):
        pass
    runs = _runs(uri, "vdp")
    parents = {r.info.run_id: r for r in runs if r.data.tags.get("zubov.role") == "parent"}
    children = [r for r in runs if r.data.tags.get("zubov.role") == "child"]
    assert len(parents) == 2 and len(children) == 4
    by_sweep = {}
    for c in children:
        by_sweep.setdefault(c.data.tags["mlflow.parentRunId"], []).append(c.info.run_name)
    assert set(by_sweep) == set(parents)
    assert sorted(map(sorted, by_sweep.values())) == [
        ["vdp depth=16 width=10", "vdp depth=2 width=10", "vdp depth=2 width=80"], ["vdp depth=4 width=20"]]
    assert {p.info.status for p in parents.values()} == {"FINISHED"}


@pytest.mark.slow
def test_a_real_multirun_nests_its_members(tmp_path):
    """python -m zubov_exp -m ...: Hydra's MULTIRUN mode is detected, one parent, two children."""
    env = {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "ZUBOV_DEBUG")}
    p = subprocess.run([sys.executable, "-m", "zubov_exp", "-m", "+experiment=vdp", "stages=[tanh]",
                        "zubov.M=100,200", f"paths.outputs={tmp_path}/out", f"paths.figures={tmp_path}/fig",
                        "progress=false"], capture_output=True, text=True, cwd=REPO_ROOT, env=env, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    runs = _runs(f"sqlite:///{tmp_path}/out/mlflow.db", "vdp")
    names = sorted(r.info.run_name for r in runs)
    assert names == ["vdp M=100", "vdp M=200", "vdp stages=[tanh] (sweep)"], names
    parent = next(r for r in runs if r.info.run_name.endswith("(sweep)"))
    assert all(r.data.tags.get("mlflow.parentRunId") == parent.info.run_id for r in runs if r is not parent)
    assert all(r.info.status == "FINISHED" for r in runs)


def test_import_committed_metrics_folders(tmp_path):
    from zubov_exp.tracking_import import import_metrics

    metrics = tmp_path / "metrics"
    for d, w, rmse in [(2, 10, 0.13), (2, 80, 0.09), (16, 40, 0.15)]:
        folder = metrics / f"abl_size_d{d}_w{w}"
        folder.mkdir(parents=True)
        (folder / "evaluate.json").write_text(json.dumps({"val_rmse": rmse, "note": "text"}))
        (folder / "train.json").write_text(json.dumps({"epochs_run": 150}))
    (metrics / "vdp").mkdir()
    (metrics / "vdp" / "ivalues.json").write_text(json.dumps({"stable_fraction": 0.38}))
    (metrics / "ablations.json").write_text("{}")  # a summary file, not a run
    uri = f"sqlite:///{tmp_path}/store/mlflow.db"
    summary = import_metrics(metrics, uri)
    assert summary["runs"] == 4
    runs = _runs(uri, "ablation_size")
    parent = [r for r in runs if r.data.tags.get("zubov.role") == "parent"]
    children = [r for r in runs if r.data.tags.get("zubov.role") == "child"]
    assert len(parent) == 1 and len(children) == 3
    by_name = {r.info.run_name: r for r in children}
    assert set(by_name) == {"ablation_size depth=2 width=10", "ablation_size depth=2 width=80",
                            "ablation_size depth=16 width=40"}
    r = by_name["ablation_size depth=2 width=80"]
    assert r.data.metrics == {"evaluate.val_rmse": 0.09, "train.epochs_run": 150.0}
    assert r.data.params["network.depth"] == "2" and r.data.params["network.width"] == "80"
    assert r.data.params["zubov.M"] == "250.0"  # from the experiment's config
    assert r.data.tags["mlflow.parentRunId"] == parent[0].info.run_id
    (v,) = _runs(uri, "vdp")
    assert v.data.metrics == {"ivalues.stable_fraction": 0.38}
    assert import_metrics(metrics, uri)["runs"] == 0  # a second import adds nothing
