"""Resumable shards and the M suggestion (pure functions, exact answers)."""

import numpy as np
import pytest

from zubov_exp.analysis import suggest_M
from zubov_exp.data.shards import config_key, run_sharded


def test_interrupted_run_resumes_and_equals_uninterrupted(tmp_path):
    x = np.arange(50.0)[:, None]
    calls = []

    def compute(rows, update, start):
        calls.append(len(rows))
        if len(calls) == 3 and fail["on"]:
            raise KeyboardInterrupt
        return {"y": rows[:, 0] ** 2}

    fail = {"on": True}
    with pytest.raises(KeyboardInterrupt):
        run_sharded(x, compute, tmp_path / "a", "k1", shard_size=10)
    assert len(list((tmp_path / "a").glob("shard_*.npz"))) == 2
    fail["on"] = False
    calls.clear()
    out = run_sharded(x, compute, tmp_path / "a", "k1", shard_size=10)
    assert calls == [10, 10, 10]  # only the three missing shards
    full = run_sharded(x, compute, tmp_path / "b", "k1", shard_size=10)
    np.testing.assert_array_equal(out["y"], full["y"])
    np.testing.assert_array_equal(out["y"], x[:, 0] ** 2)


def test_changed_key_recomputes(tmp_path):
    x = np.ones((5, 1))
    run_sharded(x, lambda r, u, s: {"y": r[:, 0]}, tmp_path, "k1", shard_size=2)
    out = run_sharded(x, lambda r, u, s: {"y": 2 * r[:, 0]}, tmp_path, "k2", shard_size=2)
    np.testing.assert_array_equal(out["y"], 2 * np.ones(5))


def test_config_key_is_stable_and_sensitive():
    a = config_key({"M": 200}, np.arange(3.0))
    assert a == config_key({"M": 200}, np.arange(3.0))
    assert a != config_key({"M": 201}, np.arange(3.0))


def test_suggest_M_lies_in_the_gap():
    rng = np.random.default_rng(0)
    I = np.concatenate([rng.uniform(0, 40, 1000), np.full(500, np.inf)])
    s = suggest_M(I, 200.0)
    assert s["gap_low"] == pytest.approx(I[np.isfinite(I)].max())
    assert s["gap_high"] == 200.0
    assert s["gap_low"] < s["M"] < 200.0
    assert s["alpha"] == pytest.approx(20.0 / s["M"])


def test_suggest_M_ignores_gaps_inside_the_cluster():
    # a cluster up to 14, a wide empty stretch to 22, then 1 % stragglers up to 150:
    # M must not be put at 18 (that would call 1 % of stable samples unstable)
    rng = np.random.default_rng(1)
    bulk = rng.uniform(0.1, 14, 990)
    stragglers = np.geomspace(22, 150, 10)
    s = suggest_M(np.concatenate([bulk, stragglers, [np.inf] * 50]), 250.0, max_above=0.005)
    assert s["gap_low"] >= stragglers[-6]
    assert s["n_above"] <= 5
    assert s["gap_low"] < s["M"] < s["gap_high"]


def test_bisection_progress_names_its_round(vdp, capsys):
    from zubov_exp.data.boundary import bisect_boundary

    s = np.array([[0.0, 0.1], [0.1, 0.0]])  # stable, near the origin
    u = np.array([[2.9, 2.9], [-2.9, -2.9]])  # outside the limit cycle
    bisect_boundary(vdp, s, u, 2, M=200.0, progress=True)
    err = capsys.readouterr().err
    assert "bisection round 1/2 [vdp]" in err and "bisection round 2/2 [vdp]" in err
