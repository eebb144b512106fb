"""Issue 25: the default engine (``zubov_values(system, x)``, no options: the compiled
per-sample kernel on the CPU) against the issue's baselines, each timed in this process.

* vdp, the paper's N = 3,000 and 30,000 (seed 0), project defaults, against scipy ``RK45``
  per sample at rtol 1e-6, atol 1e-9 (the issue's baseline) timed on a subsample and scaled
  per state; targets 300x and 1,000x. Accuracy: DOP853 at 1e-12 on a subset, bar 1e-6.
* NE39, paper settings (M 250, alpha 0.08, delta_I 1e-6, t_max 2,000, ``resync``), 12,000
  uniform states of R: absolute seconds (target < 10 s) and the ratio to the torch path
  (``solver="batched"``, its default dopri5) on a subsample. Accuracy: DOP853 at 1e-12 on a
  subset, bar 1e-5; the kernel's default pair (DOP853 8(5,3) since issue 25) and the torch
  path's dopri5 differ by their truncation errors, so that comparison has the bar 1e-6.
* WECC (29 machines), the same settings, ``N_WECC`` labels (target: 12,000 in < 60 s; the
  seconds are also given scaled to 12,000).
* Contention: the NE39 batch quiet, then beside one CPU-bound burner process; target <= 2x.

Every row records the profile that says where the time goes: mean accepted steps per sample
(``ZubovResult.n_steps``) and CPU microseconds per sample-step (all threads), against the
arithmetic floor of ~0.5 us per right-hand side of NE39's 20 states (6 per dopri5 step,
12 per DOP853 step).
``--bench-small`` shrinks every size (smoke run). ``ZX_BENCH_WECC_N`` sets N_WECC.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import accuracy, record, run_benchmark, timed, timed_cpu

from zubov_exp import load_system, zubov_values
from zubov_exp.samplers import sample_box

VDP_KW = dict(M=200.0, alpha=0.1, delta_I=1e-6)
RK45_TOL = dict(rtol=1e-6, atol=1e-9)
GRID_KW = dict(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
REF = dict(solver="scipy", method="DOP853", rtol=1e-12, atol=1e-12)
N_12K = 12_000


def _load() -> str:
    return os.getloadavg().__repr__()


@pytest.fixture(scope="module")
def sizes(small):
    if small:
        return dict(vdp=(300, 3000), rk45=20, vdp_ref=20, ne39=200, torch=40, ne39_ref=2,
                    wecc=40, wecc_ref=1, contention=200)
    return dict(vdp=(3000, 30000), rk45=200, vdp_ref=100, ne39=N_12K, torch=600, ne39_ref=12,
                wecc=int(os.environ.get("ZX_BENCH_WECC_N", 1200)), wecc_ref=2, contention=3000)


def profile(res, cpu_s: float) -> dict:
    """Mean accepted steps per sample and CPU us per sample-step (all threads)."""
    steps = float(np.sum(res.n_steps))
    return dict(mean_steps=steps / len(res.V), cpu_us_per_sample_step=1e6 * cpu_s / steps,
                stable=float(res.converged.mean()),
                mean_steps_stable=float(res.n_steps[res.converged].mean()) if res.converged.any() else 0.0,
                mean_steps_unstable=float(res.n_steps[~res.converged].mean()) if (~res.converged).any() else 0.0)


def first_call(system, x, **kw) -> float:
    """The first call's seconds (compiles, or loads the on-disk cache)."""
    return timed(zubov_values, system, x, **kw)[1]


# ---- (a) vdp -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def vdp():
    return load_system("vdp")


@pytest.fixture(scope="module")
def vdp_base(vdp, sizes):
    x = sample_box(vdp.region, sizes["vdp"][0], seed=0)
    sub = x[: sizes["rk45"]]
    _, sec = timed(zubov_values, vdp, sub, solver="scipy", method="RK45", **RK45_TOL, **VDP_KW)
    rows = np.sort(np.random.default_rng(1).choice(len(x), size=sizes["vdp_ref"], replace=False))
    ref = zubov_values(vdp, x[rows], **REF, **VDP_KW)
    rk = zubov_values(vdp, x[rows], solver="scipy", method="RK45", **RK45_TOL, **VDP_KW)
    return dict(s_per_point=sec / len(sub), rows=rows, ref=ref, rk45_acc=accuracy(rk, ref))


@pytest.mark.parametrize("size", [0, 1], ids=["paper_N", "10x_N"])
def test_vdp_default(benchmark, vdp, sizes, vdp_base, size):
    n = sizes["vdp"][size]
    x = sample_box(vdp.region, n, seed=0)
    info = dict(first_call_s=first_call(vdp, x[:64], **VDP_KW), load_before=_load())
    res, sec, cpu = run_benchmark(benchmark, lambda: zubov_values(vdp, x, **VDP_KW),
                                  rounds=3 if size == 0 else 1, cpu=True)
    assert res.solver.startswith("compiled")
    acc = accuracy(res, vdp_base["ref"], rows=vdp_base["rows"]) if size == 0 else {}
    record(benchmark, f"issue25 vdp N={n} default", sec / n, vdp_base["s_per_point"],
           f"scipy RK45 per sample, rtol 1e-6 atol 1e-9 ({sizes['rk45']} pts)", n=n,
           target=300 if size == 0 else 1000, wall_s=sec, **profile(res, cpu), **acc,
           rk45_max_dV=vdp_base["rk45_acc"]["max_dV"], load_after=_load(), **info)
    if acc:
        assert acc["max_dV"] <= 1e-6 and acc["verdicts_agree"], acc


# ---- (b) NE39 and (c) WECC -------------------------------------------------------------------

@pytest.fixture(scope="module")
def ne39():
    return load_system("ne39", stability="resync")


@pytest.fixture(scope="module")
def ne39_points(ne39, sizes):
    return sample_box(ne39.region, sizes["ne39"], seed=0)


def test_ne39_default(benchmark, ne39, ne39_points, sizes):
    x = ne39_points
    n = len(x)
    info = dict(first_call_s=first_call(ne39, x[:64], **GRID_KW), load_before=_load())
    res, sec, cpu = run_benchmark(benchmark, lambda: zubov_values(ne39, x, **GRID_KW), cpu=True)
    assert res.solver.startswith("compiled")
    nt = sizes["torch"]
    tb, t_sec, t_cpu = timed_cpu(zubov_values, ne39, x[:nt], solver="batched", **GRID_KW)
    rows = np.sort(np.random.default_rng(1).choice(n, size=sizes["ne39_ref"], replace=False))
    ref = zubov_values(ne39, x[rows], **REF, **GRID_KW)
    acc = accuracy(res, ref, rows=rows)
    torch_vs_kernel = float(np.abs(tb.V - res.V[:nt]).max())
    record(benchmark, f"issue25 ne39 N={n} resync default", sec / n, t_sec / nt,
           f"torch path solver='batched' ({nt} pts)", wall_s=sec,
           wall_s_for_12k=sec * N_12K / n, target_wall_s=10.0, torch_wall_s_for_12k=t_sec * N_12K / nt,
           torch_cpu_us_per_sample_step=1e6 * t_cpu / float(np.sum(tb.n_steps)),
           max_dV_torch_vs_kernel=torch_vs_kernel, **profile(res, cpu), **acc,
           load_after=_load(), **info)
    assert acc["max_dV"] <= 1e-5 and acc["verdicts_agree"], acc
    assert torch_vs_kernel <= 1e-6  # dop853 vs dopri5: both within their truncation error


def test_wecc_default(benchmark, sizes):
    s = load_system("wecc")
    x = sample_box(s.region, sizes["wecc"], seed=0)
    n = len(x)
    info = dict(first_call_s=first_call(s, x[:8], **GRID_KW), load_before=_load())
    res, sec, cpu = run_benchmark(benchmark, lambda: zubov_values(s, x, **GRID_KW), cpu=True)
    assert res.solver.startswith("compiled")
    k = sizes["wecc_ref"]  # k states with V < 0.99 and k the kernel calls unstable
    rows = np.sort(np.concatenate([np.nonzero(res.V < 0.99)[0][:k], np.nonzero(~res.converged)[0][:k]]))
    ref, ref_s = timed(zubov_values, s, x[rows], **REF, **GRID_KW)
    acc = accuracy(res, ref, rows=rows)
    record(benchmark, f"issue25 wecc N={n} default", sec / n, ref_s / rows.size,
           f"scipy DOP853 1e-12 per sample ({rows.size} pts)", wall_s=sec,
           wall_s_for_12k=sec * N_12K / n, target_wall_s=60.0, **profile(res, cpu), **acc,
           load_after=_load(), **info)
    assert acc["max_dV"] <= 1e-5 and acc["verdicts_agree"], acc


# ---- (d) contention ---------------------------------------------------------------------------

def test_contention(benchmark, ne39, ne39_points, sizes):
    """The NE39 batch quiet, then with one CPU-bound process spinning beside it."""
    x = ne39_points[: sizes["contention"]]
    zubov_values(ne39, x[:64], **GRID_KW)  # compiled / loaded
    quiet, q_sec, q_cpu = timed_cpu(zubov_values, ne39, x, **GRID_KW)
    load_quiet = _load()
    burner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.5)
        res, sec, cpu = run_benchmark(benchmark, lambda: zubov_values(ne39, x, **GRID_KW), cpu=True)
    finally:
        burner.kill()
        burner.wait()
    np.testing.assert_allclose(res.V, quiet.V, rtol=0, atol=1e-12)  # the same work either way
    record(benchmark, f"issue25 ne39 N={len(x)} beside a burner", sec / len(x), q_sec / len(x),
           "the same batch quiet (same process, just before)", slowdown=sec / q_sec,
           target_slowdown=2.0, quiet_wall_s=q_sec, burner_wall_s=sec, quiet_cpu_s=q_cpu,
           burner_cpu_s=cpu, load_quiet=load_quiet, load_after=_load())
