"""Sweeps through Hydra launchers (joblib, submitit) and the Optuna sweeper: one MLflow parent
run per sweep made by the launching process, its members children in other processes, the
parent ended from its members, torch threads per member, the run's objective, and the
one-line errors (unknown launcher, unknown search-space key, objective naming no stage)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import yaml
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import OmegaConf, open_dict

from zubov_exp import sweeps, tracking
from zubov_exp.__main__ import available_cores, member_threads
from zubov_exp.errors import ConfigError
from zubov_exp.paths import CONF_DIR, REPO_ROOT
from zubov_exp.sweeps import SweepCallback, check_sweep_keys, end_open_sweeps, status_of_members
from zubov_exp.tracking import PARENT_ENV, parse_objective, tracking_run

ABLATIONS = ["ablation_alpha", "ablation_M", "ablation_size", "ablation_data"]


def _runs(uri, experiment):
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    exp = client.get_experiment_by_name(experiment)
    return client.search_runs([exp.experiment_id]) if exp else []


def _compose(*overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides), return_hydra_config=True)


def _env():
    return {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "ZUBOV_DEBUG", PARENT_ENV)}


def _cli(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "zubov_exp", *args], capture_output=True, text=True,
                          cwd=REPO_ROOT, env=_env(), timeout=timeout)


def _tiny(tmp_path):
    """A sweep member that costs a second: vdp's I-values on a few samples."""
    return ["+experiment=vdp", "stages=[ivalues]", f"paths.outputs={tmp_path}/out",
            f"paths.figures={tmp_path}/fig", "progress=false"]


# --- pieces -----------------------------------------------------------------------------------

def test_member_threads_share_the_cores():
    multi = lambda launcher: OmegaConf.create({"mode": RunMode.MULTIRUN, "launcher": launcher})  # noqa: E731
    joblib = "hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher"
    assert member_threads(multi({"_target_": joblib, "n_jobs": 2}), cores=2) == 1
    assert member_threads(multi({"_target_": joblib, "n_jobs": 2}), cores=8) == 4
    assert member_threads(multi({"_target_": joblib, "n_jobs": -1}), cores=8) == 1   # all cores: 8 jobs
    assert member_threads(multi({"_target_": joblib, "n_jobs": -2}), cores=8) == 1   # 7 jobs
    assert member_threads(multi({"_target_": joblib, "n_jobs": 1}), cores=8) == 8
    assert member_threads(multi({"_target_": joblib, "n_jobs": 16}), cores=8) == 1
    submitit = "hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher"
    assert member_threads(multi({"_target_": submitit, "cpus_per_task": 3}), cores=8) == 3
    basic = "hydra._internal.core_plugins.basic_launcher.BasicLauncher"
    assert member_threads(multi({"_target_": basic}), cores=8) is None
    single = OmegaConf.create({"mode": RunMode.RUN, "launcher": {"_target_": joblib, "n_jobs": 2}})
    assert member_threads(single, cores=8) is None


def test_a_sweep_status_comes_from_its_members():
    assert status_of_members(["FINISHED", "FINISHED"]) == "FINISHED"
    assert status_of_members(["FINISHED", "KILLED"]) == "KILLED"
    assert status_of_members(["FINISHED", "RUNNING"]) == "KILLED"  # never ended: counted as killed
    assert status_of_members(["KILLED", "FAILED", "FINISHED"]) == "FAILED"
    assert status_of_members([]) == "FINISHED"


def test_objective_names_a_stage_and_a_metric():
    assert parse_objective("evaluate.val_rmse", ["generate", "train", "evaluate"]) == ("evaluate", "val_rmse")
    assert parse_objective(None, ["train"]) is None
    with pytest.raises(ConfigError, match="'evaluat'"):
        parse_objective("evaluat.val_rmse", ["generate", "train", "evaluate"])
    with pytest.raises(ConfigError, match="STAGE.METRIC"):
        parse_objective("val_rmse", ["evaluate"])


def test_swept_keys_must_exist():
    cfg = _compose("+experiment=ablation_base")
    check_sweep_keys(cfg, ["network.depth", "trainer.lr", "network", "+new.key", "hydra.sweeper.n_trials"])
    with pytest.raises(ConfigError, match=r"'network\.depthh'.*network has \[name, depth, width"):
        check_sweep_keys(cfg, ["network.depthh"])
    with pytest.raises(ConfigError, match="'trainr.lr'"):
        check_sweep_keys(cfg, ["trainr.lr"])


def test_the_optuna_sweep_config():
    cfg = _compose("+experiment=ablation_base", "+sweep=ne39_optuna")
    sw = cfg.hydra.sweeper
    assert "optuna" in sw._target_ and sw.n_trials == 6 and sw.n_jobs == 2 and sw.sampler.seed is not None
    assert set(sw.params) == {"network.depth", "network.width", "trainer.lr", "trainer.max_epochs"}
    check_sweep_keys(cfg, list(sw.params))  # every key of the search space exists
    assert "joblib" in cfg.hydra.launcher._target_ and cfg.hydra.launcher.n_jobs == 2
    assert parse_objective(cfg.objective, list(cfg.stages)) == ("evaluate", "val_rmse")
    assert cfg.hydra.callbacks.sweep.prepare == ["generate"]
    assert cfg.tracking.experiment == "ne39_optuna"
    assert not str(cfg.paths.figures).startswith(str(cfg.paths.root) + "/paper_figures")


def test_the_slurm_launcher_config():
    cfg = _compose("+experiment=ablation_size", "hydra/launcher=slurm")
    lc = cfg.hydra.launcher
    assert lc._target_.endswith("SlurmLauncher") and lc.cpus_per_task >= 1 and lc.timeout_min > 0
    assert member_threads(OmegaConf.create({"mode": RunMode.MULTIRUN, "launcher": OmegaConf.to_container(lc)})) \
        == lc.cpus_per_task


def test_the_ablation_stages_run_through_joblib_and_prepare_their_data():
    stages = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"]
    for name in ABLATIONS:
        cmd = stages[name]["cmd"]
        sweep = next(c for c in ([cmd] if isinstance(cmd, str) else cmd) if "zubov_exp -m" in c)
        assert "hydra/launcher=joblib" in sweep.split() and "hydra.launcher.n_jobs=2" in sweep.split(), name
        cfg = _compose(f"+experiment={name}", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2")
        assert cfg.hydra.callbacks.sweep.prepare == ["generate"], name
        assert cfg.hydra.callbacks.sweep._target_ == "zubov_exp.sweeps.SweepCallback"


# --- the callback, in this process --------------------------------------------------------------

@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """One MLflow store for the callback tests (making one costs seconds); an experiment each."""
    return f"sqlite:///{tmp_path_factory.mktemp('sweeps')}/mlflow.db"


@pytest.fixture
def sweep_cfg(tmp_path, store, request):
    """A multirun's config as Hydra hands it to on_multirun_start (sweep ``zubov.M=100,200``),
    tracking into the experiment named after the test."""
    cfg = _compose("+experiment=vdp", f"tracking.uri={store}", f"tracking.experiment={request.node.name}",
                   f"paths.outputs={tmp_path}/o", f"paths.figures={tmp_path}/f", "progress=false")
    with open_dict(cfg.hydra):
        cfg.hydra.overrides.task = ["+experiment=vdp", "zubov.M=100,200", "progress=false"]
        cfg.hydra.mode = RunMode.MULTIRUN
    yield cfg
    HydraConfig.instance().cfg = None
    sweeps._OPEN_SWEEPS.clear()


def _status(store, experiment):
    return {r.info.run_name.partition(" ")[2]: r.info.status for r in _runs(store, experiment)}


def _member(cfg, num, overrides, monkeypatch, exc=None, objective=None):
    """Run one member as a launcher would: its Hydra config (job.num, env_set) in place."""
    member = cfg.copy()
    with open_dict(member):
        member.hydra.job.num = num
        if objective is not None:
            member.objective = "ivalues.stable_fraction"
    HydraConfig.instance().set_config(member)
    monkeypatch.setenv(PARENT_ENV, cfg.hydra.overrides.hydra[-1].split("=", 1)[1].strip("'"))
    try:
        with tracking_run(tracking.app_config(member), overrides) as tr:
            if objective is not None:
                tr.metrics({"ivalues.stable_fraction": objective})
            if exc is not None:
                raise exc
    finally:
        monkeypatch.delenv(PARENT_ENV)


def test_the_callback_makes_one_parent_and_hands_it_to_the_members(sweep_cfg, store, monkeypatch):
    exp = sweep_cfg.tracking.experiment
    cb = SweepCallback()
    cb.on_multirun_start(config=sweep_cfg)
    assert sweep_cfg.hydra.overrides.hydra[-1] == f"++hydra.job.env_set.{PARENT_ENV}='{cb.parent}'"
    for num, (m, v) in enumerate([(100, 0.3), (200, 0.2)]):
        _member(sweep_cfg, num, ["+experiment=vdp", f"zubov.M={m}"], monkeypatch, objective=v)
    runs = {r.info.run_name: r for r in _runs(store, exp)}
    assert set(runs) == {f"{exp} (sweep)", f"{exp} M=100", f"{exp} M=200"}
    parent = runs[f"{exp} (sweep)"]
    assert parent.info.status == "RUNNING"  # until the sweep ends, not when a member does
    for m in (100, 200):
        assert runs[f"{exp} M={m}"].data.tags["mlflow.parentRunId"] == parent.info.run_id
        assert runs[f"{exp} M={m}"].data.tags["zubov.role"] == "child"
    assert runs[f"{exp} M=200"].data.metrics["objective"] == 0.2
    cb.on_multirun_end(config=sweep_cfg)
    parent = {r.info.run_name: r for r in _runs(store, exp)}[f"{exp} (sweep)"]
    assert parent.info.status == "FINISHED"
    assert parent.data.metrics["best_objective"] == 0.2
    assert parent.data.tags["zubov.best_run"] == runs[f"{exp} M=200"].info.run_id
    assert parent.data.tags["zubov.sweep_keys"] == "zubov.M"


def test_a_failed_member_fails_the_sweep(sweep_cfg, store, monkeypatch):
    cb = SweepCallback()
    cb.on_multirun_start(config=sweep_cfg)
    _member(sweep_cfg, 0, ["+experiment=vdp", "zubov.M=100"], monkeypatch)
    with pytest.raises(RuntimeError):
        _member(sweep_cfg, 1, ["+experiment=vdp", "zubov.M=200"], monkeypatch, exc=RuntimeError("boom"))
    cb.on_multirun_end(config=sweep_cfg)
    assert _status(store, sweep_cfg.tracking.experiment) == {"(sweep)": "FAILED", "M=100": "FINISHED",
                                                              "M=200": "FAILED"}


def test_an_interrupted_sweep_ends_killed(sweep_cfg, store, monkeypatch):
    cb = SweepCallback()
    cb.on_multirun_start(config=sweep_cfg)
    _member(sweep_cfg, 0, ["+experiment=vdp", "zubov.M=100"], monkeypatch)
    end_open_sweeps("KILLED")  # what main() does on Ctrl-C / SIGTERM in the launching process
    cb.on_multirun_end(config=sweep_cfg)  # (not reached then; a no-op once ended)
    assert _status(store, sweep_cfg.tracking.experiment) == {"(sweep)": "KILLED", "M=100": "FINISHED"}


# --- one-line errors, before any member runs -------------------------------------------------

def test_unknown_launcher_is_one_line(tmp_path):
    p = _cli("-m", *_tiny(tmp_path), "zubov.M=100,200", "hydra/launcher=nosuch", timeout=120)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [
        "zubov_exp: error: unknown hydra/launcher 'nosuch'; expected one of "
        "[basic, joblib, slurm, submitit_local, submitit_slurm]"]


def test_unknown_optuna_parameter_is_one_line_before_any_trial(tmp_path):
    """A search space naming a key the config lacks, in a sweep config file or on the command
    line: one line naming it, exit 2, nothing made (no store, no data, no trial)."""
    extra = tmp_path / "conf" / "sweep"
    extra.mkdir(parents=True)
    space = yaml.safe_load((CONF_DIR / "sweep" / "ne39_optuna.yaml").read_text())
    space["hydra"]["sweeper"]["params"]["network.depthh"] = "choice(2,4)"
    (extra / "bad_optuna.yaml").write_text("# @package _global_\n" + yaml.safe_dump(space))
    for args, where in [(["+sweep=bad_optuna", f"hydra.searchpath=[file://{tmp_path}/conf]"], "hydra.sweeper.params"),
                        (["+sweep=ne39_optuna", "network.depthh=choice(2,4)"], "the sweep")]:
        p = _cli("-m", "+experiment=ablation_base", *args, f"paths.outputs={tmp_path}/out", timeout=120)
        assert p.returncode == 2, p.stderr[-2000:]
        lines = [ln for ln in p.stderr.strip().splitlines() if not ln.startswith("[")]  # Hydra's log lines
        assert len(lines) == 1 and lines[0].startswith(
            f"zubov_exp: error: unknown parameter 'network.depthh' in {where}; network has [name, depth, width"), lines
        assert not (tmp_path / "out").exists()


def test_optuna_needs_an_objective_and_the_objective_a_stage(tmp_path):
    p = _cli("-m", *_tiny(tmp_path), "hydra/sweeper=optuna", "sampler.n=choice(50,100)", timeout=120)
    assert p.returncode == 2 and p.stderr.strip().splitlines()[-1] == (
        "zubov_exp: error: an Optuna sweep needs objective=STAGE.METRIC (e.g. objective=evaluate.val_rmse)")
    p = _cli(*_tiny(tmp_path), "objective=evaluate.val_rmse", timeout=120)
    assert p.returncode == 2 and p.stderr.strip().splitlines()[-1] == (
        "zubov_exp: error: objective 'evaluate.val_rmse': stage 'evaluate' is not run; stages are [ivalues]")
    assert not (tmp_path / "out" / "mlflow.db").exists()


@pytest.mark.slow
def test_objective_naming_no_metric_is_one_line(tmp_path):
    p = _cli(*_tiny(tmp_path), "sampler.n=20", "objective=ivalues.nope", timeout=300)
    assert p.returncode == 2, p.stderr[-2000:]
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("zubov_exp: error: objective 'ivalues.nope': stage 'ivalues' wrote no number 'nope'; "
                           "it wrote [") and "stable_fraction" in last


# --- real sweeps in other processes --------------------------------------------------------------

def _check_one_parent(uri, experiment, n, launcher):
    runs = _runs(uri, experiment)
    parents = [r for r in runs if r.data.tags.get("zubov.role") == "parent"]
    children = [r for r in runs if r.data.tags.get("zubov.role") == "child"]
    assert len(parents) == 1 and len(children) == n, [r.info.run_name for r in runs]
    (parent,) = parents
    assert parent.data.tags["zubov.launcher"] == launcher
    assert all(c.data.tags["mlflow.parentRunId"] == parent.info.run_id for c in children)
    assert {c.info.status for c in children} == {"FINISHED"} and parent.info.status == "FINISHED"
    launching_pid = parent.data.tags[tracking.SWEEP_TAG].rpartition("-")[2]
    assert launching_pid not in {c.data.tags["zubov.pid"] for c in children}  # the members ran elsewhere
    for c in children:
        assert c.data.metrics["objective"] == c.data.metrics["ivalues.stable_fraction"]
    assert parent.data.metrics["best_objective"] == min(c.data.metrics["objective"] for c in children)
    return parent, children


def _launched_sweep(tmp_path, sizes: str, launcher: str, *launcher_args: str) -> list:
    """A tiny vdp sweep over ``sampler.n=<sizes>`` through ``launcher``: its children, after
    the one-parent checks of :func:`_check_one_parent`."""
    p = _cli("-m", *_tiny(tmp_path), f"sampler.n={sizes}", "objective=ivalues.stable_fraction",
             f"hydra/launcher={launcher}", *launcher_args)
    assert p.returncode == 0, p.stderr[-3000:]
    _, children = _check_one_parent(f"sqlite:///{tmp_path}/out/mlflow.db", "vdp", len(sizes.split(",")), launcher)
    return children


@pytest.mark.slow
def test_joblib_sweep_is_one_parent_with_children_in_two_processes(tmp_path):
    children = _launched_sweep(tmp_path, "40,60,80,100", "joblib", "hydra.launcher.n_jobs=2")
    assert len({c.data.tags["zubov.pid"] for c in children}) == 2  # two workers, side by side
    assert sorted(c.info.run_name for c in children) == ["vdp n=100", "vdp n=40", "vdp n=60", "vdp n=80"]
    want = str(max(1, available_cores() // 2))
    assert {c.data.tags["zubov.torch_threads"] for c in children} == {want}


@pytest.mark.slow
def test_submitit_local_sweep(tmp_path):
    children = _launched_sweep(tmp_path, "40,60", "submitit_local", "hydra.launcher.timeout_min=10")
    assert {c.data.tags["zubov.torch_threads"] for c in children} == {"1"}  # cpus_per_task unset: 1


@pytest.mark.slow
def test_optuna_trials_are_children_with_their_objective(tmp_path):
    p = _cli("-m", *_tiny(tmp_path), "hydra/sweeper=optuna", "hydra.sweeper.n_trials=3", "hydra.sweeper.n_jobs=2",
             "hydra.sweeper.sampler.seed=1", "sampler.n=choice(40,60,80,100)", "objective=ivalues.stable_fraction",
             "hydra/launcher=joblib", "hydra.launcher.n_jobs=2")
    assert p.returncode == 0, p.stderr[-3000:]
    parent, children = _check_one_parent(f"sqlite:///{tmp_path}/out/mlflow.db", "vdp", 3, "joblib")
    assert parent.data.tags["zubov.sweeper"] == "optuna" and parent.info.run_name.endswith("(optuna)")
    best = yaml.safe_load((tmp_path / "out" / "multirun" / "vdp" / "optimization_results.yaml").read_text())
    assert parent.data.metrics["best_objective"] == pytest.approx(best["best_value"])
