"""The Hydra app: composition, typed validation, stages, MLflow, CLI errors."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf

from zubov_exp.app import run
from zubov_exp.config import ConfigError, validate
from zubov_exp.paths import CONF_DIR, REPO_ROOT
from zubov_exp.systems.registry import available_systems, build_system, system_config


def test_every_system_config_builds_and_is_at_equilibrium():
    names = available_systems()
    assert "vdp" in names
    for name in names:
        system = build_system(system_config(name))
        f0 = np.asarray(system.f(system.equilibrium[None, :]))
        assert np.abs(f0).max() < 1e-8, name
        assert system.region.contains(system.equilibrium[None, :])[0], name
        assert len(system.state_names) == system.dim


def test_vdp_experiment_composes_with_paper_values(app_cfg):
    cfg = app_cfg()
    typed = validate(cfg)
    assert (typed.zubov.M, typed.zubov.alpha, typed.zubov.delta_I) == (200.0, 0.1, 1e-6)
    assert typed.stages == ["tanh", "ivalues", "levelcurves"]


def test_vdp_stages_write_figures_metrics_and_mlflow(app_cfg, tmp_path):
    cfg = app_cfg()
    out = run(cfg, ["+experiment=vdp", "sampler.n=200"])
    iv = out["ivalues"]
    assert iv["n_samples"] == 200
    assert iv["gap_low"] < iv["suggested_M"] < iv["gap_high"] <= 200.0
    assert 0.2 < iv["stable_fraction"] < 0.6
    assert out["levelcurves"]["n_misclassified"] == 0
    for stem in ("tanh", "vdp_ivalues", "vdp_levelcurves"):
        assert (tmp_path / "figures" / f"{stem}.png").stat().st_size > 10_000
    saved = json.loads((tmp_path / "figures/metrics/vdp/ivalues.json").read_text())
    assert saved["suggested_M"] == iv["suggested_M"]

    import mlflow

    mlflow.set_tracking_uri(f"sqlite:///{tmp_path}/mlflow.db")
    runs = mlflow.search_runs(experiment_names=["vdp"])
    assert len(runs) == 1
    assert runs["metrics.ivalues.stable_fraction"].iloc[0] == pytest.approx(iv["stable_fraction"])
    assert runs["params.zubov.M"].iloc[0] == "200.0"
    client = mlflow.tracking.MlflowClient()
    arts = {a.path for a in client.list_artifacts(runs["run_id"].iloc[0])}
    assert {"config.yaml", "figures", "metrics"} <= arts


def test_rerun_resumes_from_shards(app_cfg, tmp_path):
    cfg = app_cfg("stages=[ivalues]", "tracking.enabled=false")
    first = run(cfg)["ivalues"]
    (shard,) = (tmp_path / "outputs/vdp").glob("ivalues-*/shard_00000.npz")
    mtime = os.stat(shard).st_mtime_ns
    second = run(cfg)["ivalues"]
    assert os.stat(shard).st_mtime_ns == mtime  # loaded, not recomputed
    assert second["stable_fraction"] == first["stable_fraction"]


@pytest.mark.parametrize("override, msg", [
    ("zubov.M=-5", r"zubov.M must be a positive finite number, got -5"),
    ("zubov.alpha=-0.1", r"zubov.alpha must be a positive finite number, got -0.1"),
    ("zubov.delta_I=0", r"zubov.delta_I must be a positive finite number, got 0"),
    ("sampler.n=0", r"sampler.n must be >= 1, got 0"),
    ("sampler.kind=halton", r"sampler.kind must be 'uniform' or 'sobol', got 'halton'"),
    ("solver.rtol=-1e-3", r"solver.rtol must be a positive"),
    ("stages=[ivalues,plot]", r"unknown stage\(s\) \['plot'\]"),
    ("cct.t_range=[1.0,0.5]", r"cct.t_range must be \[lo, hi\].*got \[1.0, 0.5\]"),
    ("cct.t_range=[0.0,1.0]", r"0 < lo < hi"),
    ("cct.tol=5.0", r"cct.tol must lie in \(0, 1.99\) s.*got 5.0"),
    ("cct.cases=0", r"cct.cases must be a positive"),
    ("model.false_unstable_target=1.5", r"model.false_unstable_target must lie in \(0, 1\), got 1.5"),
])
def test_out_of_range_config_fails_before_work(app_cfg, override, msg):
    with pytest.raises(ConfigError, match=msg):
        validate(app_cfg(override))


def test_threshold_and_false_unstable_target_exclude_each_other(app_cfg):
    with pytest.raises(ConfigError, match=r"model.threshold = 0.5 and model.false_unstable_target"
                                          r" = 0.02: set one of them"):
        validate(app_cfg("model.threshold=0.5", "model.false_unstable_target=0.02"))


def test_sampler_region_low_ge_high(app_cfg):
    cfg = app_cfg("sampler.low=[-3,2]", "sampler.high=[3,1]")
    with pytest.raises(ConfigError, match=r"coordinate 1 has low=2.0 >= high=1.0"):
        validate(cfg)


@pytest.mark.parametrize("override", ["zubov.MM=3", "sampler.nn=3", "system=vdpp", "solver=rk99"])
def test_config_typos_fail_at_composition(app_cfg, override):
    with pytest.raises(ConfigCompositionException):
        app_cfg(override)


def test_unknown_system_parameter_in_config(app_cfg):
    cfg = app_cfg("tracking.enabled=false", "+system.muu=2")
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['muu'\]"):
        run(cfg)


def test_wrong_type_fails_at_composition(app_cfg):
    with pytest.raises(ConfigCompositionException, match="sampler.n"):
        app_cfg("sampler.n=many")


def _cli(*args):
    env = dict(os.environ, HYDRA_FULL_ERROR="0")
    return subprocess.run([sys.executable, "-m", "zubov_exp", *args], capture_output=True,
                          text=True, cwd=REPO_ROOT, env=env, timeout=120)


def test_cli_bad_value_is_a_clear_error_not_a_traceback():
    p = _cli("+experiment=vdp", "zubov.M=-5", "tracking.enabled=false")
    assert p.returncode == 2
    assert "zubov_exp: error: zubov.M must be a positive finite number, got -5" in p.stderr
    assert "Traceback" not in p.stderr


def test_cli_typo_names_the_key():
    p = _cli("+experiment=vdp", "zubov.MM=3", "tracking.enabled=false")
    assert p.returncode != 0
    assert "MM" in p.stderr and "Traceback" not in p.stderr


def test_conf_tree_is_where_the_app_looks():
    assert (CONF_DIR / "config.yaml").is_file()
    assert OmegaConf.load(CONF_DIR / "experiment" / "vdp.yaml").name == "vdp"


def test_one_stage_registry_covers_the_declared_stages():
    """zubov_exp.config.STAGES (what the config validates against) is exactly the set of
    stages registered by app/stages.py and app/learning.py; a stray name cannot register."""
    from zubov_exp.app.main import stage_functions
    from zubov_exp.app.registry import stage
    from zubov_exp.config import STAGES

    assert sorted(stage_functions()) == sorted(STAGES)
    with pytest.raises(ValueError, match=r"stage 'plot' is not declared"):
        stage("plot")
