"""The scaling study (issue 27): its fits recover known exponents, it resumes from finished
members, its shipped model names its system for the certify CLI, and the small profile runs
it at toy size."""

from __future__ import annotations

import importlib.util
import json
import shlex
from argparse import Namespace

import numpy as np
import pytest

from zubov_exp.paths import REPO_ROOT
from zubov_exp.studies import scaling


def test_power_law_fit_recovers_a_known_exponent_exactly_without_noise():
    x = np.array([3, 4, 5, 10, 29, 48], dtype=float)
    fit = scaling.fit_power_law(x, 0.02 * x ** 1.7)
    assert fit["slope"] == pytest.approx(1.7, abs=1e-10)
    assert fit["intercept"] == pytest.approx(np.log(0.02), abs=1e-10)
    assert max(abs(r) for r in fit["residuals"]) < 1e-10
    assert fit["n"] == 6


def test_power_law_interval_covers_the_true_exponent_about_95_percent_of_the_time():
    rng = np.random.default_rng(7)
    x = np.array([16, 32, 64, 128, 256], dtype=float)
    hits, slopes = 0, []
    for _ in range(400):
        y = 0.3 * x ** -0.5 * np.exp(0.1 * rng.standard_normal(x.size))
        fit = scaling.fit_power_law(x, y)
        lo, hi = fit["ci95"]
        hits += lo <= -0.5 <= hi
        slopes.append(fit["slope"])
    # 400 draws of a 95 % interval: coverage 0.95 +- 0.011 (1 sd); 0.92..0.98 is > 2.5 sd
    assert 0.92 <= hits / 400 <= 0.98
    assert np.mean(slopes) == pytest.approx(-0.5, abs=0.02)


def test_growth_test_tells_exponential_from_polynomial_growth():
    m = np.array([3, 4, 5, 10, 29, 48], dtype=float)
    rng = np.random.default_rng(3)
    noise = np.exp(0.03 * rng.standard_normal(m.size))
    poly = scaling.growth_test(m, 1e-3 * m ** 3 * noise)
    expo = scaling.growth_test(m, 1e-3 * np.exp(0.15 * m) * noise)
    assert poly["verdict"] == "power law" and poly["delta_aic"] > 2
    assert poly["power_law"]["ci95"][0] < 3 < poly["power_law"]["ci95"][1]
    assert expo["verdict"] == "exponential" and expo["delta_aic"] < -2
    assert expo["exponential"]["rate"] == pytest.approx(0.15, abs=0.01)
    # an exponential bends upward on log-log: a positive quadratic term
    assert expo["curvature"]["ci95"][0] > 0
    assert poly["curvature"]["ci95"][0] < 0 < poly["curvature"]["ci95"][1]


@pytest.mark.parametrize("x,y,match", [
    ([1, 2, 3], [1, -2, 3], "positive"),
    ([1, 2, 3], [1, 2], "one length"),
    ([1, 2], [1, 2], "more than 2 points"),
])
def test_bad_fit_input_is_named(x, y, match):
    with pytest.raises(ValueError, match=match):
        scaling.fit_power_law(x, y)


def _point(grid, m, n_train, width, rmse, stable=0.5, stability="no_slip"):
    return {"grid": grid, "stability": stability, "m": m, "n_train": n_train, "width": width,
            "n_neurons": scaling.DEPTH * width, "rmse": rmse, "val_stable_fraction": stable}


def test_study_fits_leave_out_grids_whose_V_is_constant_on_R():
    budget = scaling.Budget(n_train=(10, 30))
    widths = (8, 16, 32)
    grids = [("a", 3, 0.5), ("b", 5, 0.5), ("c", 10, 0.5), ("d", 29, 0.5), ("e", 48, 0.0)]
    points = [_point(g, m, n, w, 1e-3 * m ** 2 * (2 * w) ** -0.5, stable=s)
              for g, m, s in grids for n in budget.n_train for w in widths]
    fits = scaling.study_fits(points, budget, widths)
    assert fits["m"]["excluded_grids"] == [{"grid": "e", "m": 48}]
    assert fits["m"]["slope"] == pytest.approx(2.0, abs=1e-9)
    assert fits["m"]["n_neurons"] == 64
    assert fits["n_neurons"]["slope"] == pytest.approx(-0.5, abs=1e-9)
    assert fits["n_neurons"]["grid"] == "d"  # no wecc here: the largest grid in the fit


def test_finished_members_are_read_not_recomputed(tmp_path, monkeypatch):
    import zubov_exp as zx

    args = Namespace(outputs=tmp_path, small=True)
    budget, widths = scaling.SMALL, scaling.SMALL_WIDTHS
    for grid, stab in scaling._systems(True):
        key = scaling.settings_key(grid, stab, budget)
        for n in budget.n_train:
            for w in widths:
                p = tmp_path / "scaling" / "members" / f"{scaling.member_name(grid, stab, n, w)}.json"
                p.parent.mkdir(parents=True, exist_ok=True)
                p.write_text(json.dumps({"grid": grid, "n_train": n, "width": w, "settings_key": key}))

    def no_training(*a, **k):
        raise AssertionError("a finished member was recomputed")

    # the labels: 4 samples, 3 of them stable (one of those above the level), 1 unstable
    fake = {"V": np.array([0.2, 0.5, 0.995, 1.0]), "kind": np.zeros(4, np.int8),
            "wall_time": np.full(4, 0.5), "traj": np.arange(4)}
    monkeypatch.setattr(zx, "load_system", lambda *a, **k: Namespace(dim=6))
    monkeypatch.setattr(scaling, "label_sets", lambda *a, **k: (fake, fake))
    monkeypatch.setattr(scaling, "train_member", no_training)
    points = scaling.run_members(args, budget, widths)
    assert len(points) == len(scaling._systems(True)) * len(budget.n_train) * len(widths)
    assert points[0]["val_stable_fraction"] == pytest.approx(0.75, abs=1e-12)
    assert points[0]["val_stable_V_above_level"] == pytest.approx(1 / 3, abs=1e-12)
    assert points[0]["val_stable_median_V"] == pytest.approx(0.5, abs=1e-12)
    # other settings (another budget) make the same files stale: then the work is redone
    with pytest.raises(AssertionError, match="recomputed"):
        scaling.run_members(args, scaling.Budget(n_train=(40, 100), n_val=61, epochs=3), widths)


def test_shipped_model_config_gives_certify_the_no_slip_wecc_system(tmp_path):
    from zubov_exp.certify.__main__ import system_params

    budget = scaling.Budget(n_train=(10, 30))
    src = tmp_path / "scaling" / "models"
    points = [_point("wecc", 29, n, w, r) for n, w, r in ((30, 8, 0.2), (30, 16, 0.1), (10, 16, 0.05))]
    points.append(_point("ne39", 10, 30, 16, 0.01))
    for p in points:
        d = src / scaling.member_name(p["grid"], "no_slip", p["n_train"], p["width"])
        d.mkdir(parents=True)
        (d / "model.json").write_text("{}")
    dest = tmp_path / "wecc"
    got = scaling.ship(points, Namespace(outputs=tmp_path), budget, dest)
    assert got["grid"] == "wecc" and got["width"] == 16 and got["n_train"] == 30
    assert [p["shipped"] for p in points] == [False, True, False, False]
    assert (dest / "model.json").is_file()
    params = system_params(dest, "wecc", [])
    assert params["stability"] == "no_slip" and params["network"] == "andes:wecc/wecc_gencls.xlsx"


def test_small_profile_runs_the_study_at_toy_size_and_shrinks_the_certificate(monkeypatch):
    """run.py runs the scaling and certify_wecc commands as written; the profile's variable
    makes the certificate small (the study's toy size: tests/test_profile.py)."""
    from zubov_exp import profile
    from zubov_exp.certify.__main__ import small_profile

    spec = importlib.util.spec_from_file_location("small_run", REPO_ROOT / "experiments/small/run.py")
    small = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(small)
    cmd = ".venv/bin/python -m zubov_exp.certify --model models/wecc --system wecc --kind statistical " \
          "--n 5000 --out paper_figures/metrics/wecc/certificate.json"
    assert small.small_command(cmd) == shlex.split(cmd)
    monkeypatch.setenv(profile.ENV, "small")
    args = Namespace(n=5000, min_width=None, out=str(REPO_ROOT / "paper_figures/metrics/wecc/certificate.json"),
                     figure=None, attach=False, model="models/wecc")
    small_profile(args)
    assert args.n == 400 and args.out == str(small.FIGS / "metrics/wecc/certificate.json")
    assert small.main(["scaling", "certify_wecc", "--dry-run"]) == 0
