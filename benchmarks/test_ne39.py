"""Algorithm 1 on NE39 (paper settings) against scipy DOP853 per sample, in both stability
notions.

12,000 uniform samples of R (seed 0), M = 250, alpha = 0.08, delta_I = 1e-6, t_max = 2,000,
default tolerances. Targets: 12,000 trajectories in under 30 s on 2 cores in the paper's
``resync`` notion, under 15 s in ``no_slip`` (an unstable sample stops at its first pole slip
instead of running until z > M). The baseline is scipy DOP853 at 1e-12 per sample on a random
subset, in the same notion (also the accuracy reference; its mix of stable and unstable
samples sets its cost, so the ratio is of per-point averages).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import accuracy, compile_or_skip, record, run_benchmark, timed

from zubov_exp import load_system, zubov_values
from zubov_exp.samplers import sample_box

KW = dict(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
#: seconds for 12,000 samples, by stability notion (issue 13)
TARGET_S = {"resync": 30.0, "no_slip": 15.0}
N_FULL = 12_000


@pytest.fixture(scope="module")
def sizes(small):
    return dict(n=200, n_ref=4) if small else dict(n=N_FULL, n_ref=30)


@pytest.fixture(scope="module", params=list(TARGET_S))
def system(request):
    return load_system("ne39", stability=request.param)


@pytest.fixture(scope="module")
def points(system, sizes):
    return sample_box(system.region, sizes["n"], seed=0)  # the same states in both notions


@pytest.fixture(scope="module")
def ref(system, points, sizes):
    sub = np.sort(np.random.default_rng(1).choice(len(points), size=sizes["n_ref"], replace=False))
    res, sec = timed(zubov_values, system, points[sub], solver="scipy", method="DOP853",
                     rtol=1e-12, atol=1e-12, **KW)
    return sub, res, sec / sub.size


@pytest.mark.parametrize("variant", ["default", "batched", "compiled"])
def test_ne39(benchmark, system, points, ref, variant):
    kw = dict(KW, **{"default": {}, "batched": dict(solver="batched"),
                     "compiled": dict(compile=True)}[variant])
    info = {}
    if variant == "compiled":
        info["first_call_s"] = compile_or_skip(lambda: zubov_values(system, points[:64], **kw))
    res, sec = run_benchmark(benchmark, lambda: zubov_values(system, points, **kw))
    sub, ref_res, ref_s = ref
    acc = accuracy(res, ref_res, rows=sub)
    n = len(points)
    record(benchmark, f"ne39 N={n} {system.stability} {variant}", sec / n, ref_s,
           f"scipy DOP853 1e-12 per sample ({sub.size} pts)", wall_s=sec,
           wall_s_for_12k=sec * N_FULL / n, target_wall_s=TARGET_S[system.stability],
           stable=float(res.converged.mean()), **acc, **info)
    assert acc["max_dV"] <= 1e-6 and acc["verdicts_agree"], acc

