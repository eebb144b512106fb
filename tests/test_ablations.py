"""The ablation summariser on fabricated metric files, and the ablation configs' run names."""

from __future__ import annotations

import importlib
import json
import subprocess
import sys

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from zubov_exp.config import validate
from zubov_exp.paths import CONF_DIR


@pytest.fixture(scope="module")
def summarize():
    return importlib.import_module("zubov_exp.studies.summarize_ablations")


def _member(root, name, rmse, *, n_traj=3000, n_params=25000, epochs=100, fs=0.1, fu=0.01,
            stages=("generate", "train", "evaluate")):
    d = root / name
    d.mkdir(parents=True)
    content = {
        "generate": {"train_n_traj": n_traj, "train_size": int(4.7 * n_traj), "val_n_traj": 2000,
                     "val_size": 9400, "train_n_stable_traj": int(0.92 * n_traj),
                     "train_seconds": 1.0, "val_seconds": 1.0},
        "train": {"n_parameters": n_params, "best_val_loss": rmse ** 2, "epochs_run": epochs,
                  "training_seconds": 2.0},
        "evaluate": {"val_rmse": rmse, "val_rmse_inner": 0.8 * rmse, "val_rmse_outer": 3 * rmse,
                     "val_max_abs": 5 * rmse, "val_p25": -rmse / 2, "val_p75": rmse / 2,
                     "val_verdict_accuracy": 0.98, "val_verdict_false_stable_rate": fs,
                     "val_verdict_false_unstable_rate": fu, "val_n": 9400},
    }
    for stage in stages:
        (d / f"{stage}.json").write_text(json.dumps(content[stage]))


@pytest.fixture
def fabricated(tmp_path):
    metrics = tmp_path / "metrics"
    rng = np.random.default_rng(0)
    for a in (0.02, 0.04, 0.08, 0.16, 0.32):
        _member(metrics, f"abl_alpha_{a}", 0.01 + abs(np.log(a / 0.08)) * 0.01, fs=a)
    for M in (40.0, 60.0, 120.0, 250.0, 1000.0):
        for alpha in ("None", "0.08"):
            _member(metrics, f"abl_M_{M}_alpha_{alpha}", 0.02 + 1.0 / M)
    for d in (2, 4, 8, 16):
        for w in (10, 20, 40, 80):
            _member(metrics, f"abl_size_d{d}_w{w}", 0.1 / np.sqrt(d * w), n_params=d * w * w)
    ns = [750, 1500, 3000, 6000, 12000]
    for n in ns:  # RMSE = 2 n^-1/2 with 2 % multiplicative noise
        _member(metrics, f"abl_data_n{n}", 2.0 * n ** -0.5 * np.exp(rng.normal(0, 0.02)),
                n_traj=n)
    _member(metrics, "abl_data_n24000", 0.01, n_traj=24000, stages=("generate", "train"))
    (metrics / "ne39").mkdir()  # other runs' folders are ignored
    return tmp_path, metrics, ns


def test_summary_figures_and_table(fabricated, summarize):
    root, metrics, ns = fabricated
    figs = root / "figs"
    out = summarize.main(metrics, figs)
    for sweep in ("alpha", "M", "size", "data"):
        assert (figs / f"ablation_{sweep}.png").stat().st_size > 10_000
        assert out[sweep]["figure"] == f"ablation_{sweep}.png"
    assert len(out["alpha"]["rows"]) == 5
    assert sorted(r["alpha"] for r in out["alpha"]["rows"]) == [0.02, 0.04, 0.08, 0.16, 0.32]
    assert len(out["M"]["rows"]) == 10
    rule = [r for r in out["M"]["rows"] if r["alpha_rule"]]
    assert len(rule) == 5 and all(r["alpha_value"] == pytest.approx(20 / r["M"]) for r in rule)
    assert {(r["depth"], r["width"]) for r in out["size"]["rows"]} == {
        (d, w) for d in (2, 4, 8, 16) for w in (10, 20, 40, 80)}
    assert out["incomplete"] == ["abl_data_n24000"]  # no evaluate.json: skipped
    # RMSE = 0.1 / sqrt(depth x width): slope -1/2 against the number of neurons
    assert out["size"]["fit_neurons"]["slope"] == pytest.approx(-0.5)
    saved = json.loads((metrics / "ablations.json").read_text())
    assert saved["data"]["fit"] == out["data"]["fit"]


def test_data_size_fit(fabricated, summarize):
    _, metrics, ns = fabricated
    out = summarize.main(metrics, fabricated[0] / "figs")
    fit = out["data"]["fit"]
    rows = sorted(out["data"]["rows"], key=lambda r: r["n"])
    assert [r["n"] for r in rows] == ns
    slope, intercept = np.polyfit(np.log(ns), np.log([r["val_rmse"] for r in rows]), 1)
    assert fit["slope"] == pytest.approx(slope) and fit["intercept"] == pytest.approx(intercept)
    lo, hi = fit["slope_ci95"]
    assert lo < fit["slope"] < hi
    assert fit["dof"] == 3 and fit["t_0975"] == pytest.approx(3.182, abs=1e-3)
    assert hi - lo == pytest.approx(2 * fit["t_0975"] * fit["slope_stderr"])
    assert fit["theory_in_ci95"] and abs(fit["slope"] + 0.5) < 0.05


def test_loglog_fit_exact_power_law(summarize):
    n = np.array([100, 200, 400, 800])
    fit = summarize.loglog_fit(n, 3.0 * n ** -0.7)
    assert fit["slope"] == pytest.approx(-0.7) and fit["slope_stderr"] == pytest.approx(0, abs=1e-12)
    assert not fit["theory_in_ci95"]
    with pytest.raises(ValueError, match=">= 3 points"):
        summarize.loglog_fit([1, 2], [1, 2])


def test_no_results_is_an_error(tmp_path, summarize):
    with pytest.raises(SystemExit, match="no ablation results"):
        summarize.main(tmp_path, tmp_path)


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_command_line(fabricated):
    root, metrics, _ = fabricated
    figs = root / "cli"
    res = subprocess.run([sys.executable, "-m", "zubov_exp.studies.summarize_ablations",
                          "--metrics", str(metrics), "--figures", str(figs)],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert "slope" in res.stdout and (figs / "ablation_data.png").exists()


@pytest.mark.parametrize("experiment,overrides,sweep,expected", [
    ("ablation_alpha", ["zubov.alpha=0.16"], "alpha", {"alpha": 0.16}),
    ("ablation_M", ["zubov.M=120", "zubov.alpha=null"], "M", {"M": 120.0, "alpha": None}),
    ("ablation_M", ["zubov.M=40", "zubov.alpha=0.08"], "M", {"M": 40.0, "alpha": 0.08}),
    ("ablation_size", ["network.depth=8", "network.width=80"], "size", {"depth": 8, "width": 80}),
    ("ablation_data", ["data.n_traj_train=1500"], "data", {"n": 1500}),
])
def test_config_names_parse_back(summarize, experiment, overrides, sweep, expected):
    """Each sweep member writes its own metrics folder, and the summariser reads the swept
    values back from its name; the members never export over models/ne39."""
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+experiment={experiment}", *overrides])
    typed = validate(cfg)
    match = summarize.PATTERNS[sweep].match(typed.name)
    assert match, typed.name
    got = {k: (int(v) if k in ("depth", "width", "n") else summarize._number(v))
           for k, v in match.groupdict().items()}
    assert got == expected
    assert typed.evaluate.export is None
    assert typed.stages == ["generate", "train", "evaluate"]
    assert typed.tracking.experiment == f"ablation_{sweep}"
    assert typed.trainer.name == "ablation"
