"""Benchmark: batched Algorithm 1 vs the scipy per-sample loop on Example 1 (van der Pol).

All timings are measured in this one process on the same 3,000 points (the paper's N, seed 0,
box [-3, 3]^2), so the ratios are meaningful on a noisy shared machine; absolute seconds are
printed for reference. Baselines:

* scipy ``RK45`` (the same Dormand-Prince 5(4) pair) at the batched solver's tolerances,
  per sample, on all points (or ``--n-scipy``);
* scipy ``DOP853`` at rtol = atol = 1e-12 (the accuracy reference), on a random subset.

The batched V is checked against DOP853 on that subset (max |dV| where V < 0.99).
Run: ``.venv/bin/python benchmarks/bench_vdp.py`` (add ``--json FILE`` to save the numbers).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from _report import report

from zubov_exp import load_system, zubov_values
from zubov_exp.samplers import sample_box

PAPER_SECONDS_PER_POINT = 0.03  # MATLAB ode45, 2.4 GHz Core i9 (paper, Example 1)


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=3000)
    ap.add_argument("--n-scipy", type=int, default=3000, help="points for the RK45 loop")
    ap.add_argument("--n-ref", type=int, default=300, help="points for the DOP853 1e-12 loop")
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--atol", type=float, default=1e-10)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    system = load_system("vdp")
    x = sample_box(system.region, args.n, seed=0)
    kw = dict(M=200.0, alpha=0.1, delta_I=1e-6)
    zubov_values(system, x[:50], **kw)  # warm-up (torch kernels, allocator)

    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        fast = zubov_values(system, x, rtol=args.rtol, atol=args.atol, **kw)
        times.append(time.perf_counter() - t0)
    t_batched = min(times) / args.n

    rng = np.random.default_rng(1)
    sub = np.sort(rng.choice(args.n, size=min(args.n_ref, args.n), replace=False))
    t0 = time.perf_counter()
    ref = zubov_values(system, x[sub], solver="scipy", method="DOP853", rtol=1e-12, atol=1e-12, **kw)
    t_dop853 = (time.perf_counter() - t0) / sub.size

    ns = min(args.n_scipy, args.n)
    t0 = time.perf_counter()
    rk45 = zubov_values(system, x[:ns], solver="scipy", method="RK45", rtol=args.rtol,
                        atol=args.atol, **kw)
    t_rk45 = (time.perf_counter() - t0) / ns

    ok = ref.V < 0.99
    in_sub = np.isin(np.arange(ns), sub)
    out = {
        "n_points": args.n,
        "torch_threads": torch.get_num_threads(),
        "batched_rtol": args.rtol,
        "batched_atol": args.atol,
        "batched_seconds_per_point": t_batched,
        "scipy_rk45_seconds_per_point": t_rk45,
        "scipy_rk45_points": ns,
        "scipy_dop853_1e-12_seconds_per_point": t_dop853,
        "scipy_dop853_points": int(sub.size),
        "speedup_vs_scipy_rk45_same_tol": t_rk45 / t_batched,
        "speedup_vs_scipy_dop853_1e-12": t_dop853 / t_batched,
        "speedup_vs_paper_0.03s": PAPER_SECONDS_PER_POINT / t_batched,
        "max_abs_dV_batched_vs_dop853_where_V<0.99": float(np.abs(fast.V[sub] - ref.V)[ok].max()),
        "max_abs_dV_rk45_vs_dop853_where_V<0.99": float(
            np.abs(rk45.V[sub[sub < ns]] - ref.V[sub < ns])[ok[sub < ns]].max()) if in_sub.any() else None,
        "n_compared": int(ok.sum()),
        "verdicts_agree": bool((fast.status[sub] == ref.status).all()),
        "stable_fraction": float(fast.converged.mean()),
    }
    return report(out, args.json, width=48)


if __name__ == "__main__":
    main()
