"""Benchmark: batched Algorithm 1 on 6,000 NE39 samples vs the scipy per-sample loop.

The scipy loop (DOP853 at rtol = atol = 1e-12, the accuracy reference, and RK45 at the
batched solver's tolerances) runs on a random subset; seconds per point are compared in
this one process. Run: ``.venv/bin/python benchmarks/bench_ne39.py [--n 6000 --n-scipy 30]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from _report import report

from zubov_exp import load_system, zubov_values
from zubov_exp.samplers import sample_box


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=6000)
    ap.add_argument("--n-scipy", type=int, default=30)
    ap.add_argument("--D", type=float, default=100.0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    system = load_system("ne39", D=args.D)
    x = sample_box(system.region, args.n, seed=0)
    kw = dict(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
    zubov_values(system, x[:20], **kw)  # warm-up
    t0 = time.perf_counter()
    fast = zubov_values(system, x, progress=True, **kw)
    wall = time.perf_counter() - t0

    sub = np.sort(np.random.default_rng(1).choice(args.n, size=args.n_scipy, replace=False))
    t0 = time.perf_counter()
    ref = zubov_values(system, x[sub], solver="scipy", method="DOP853", rtol=1e-12, atol=1e-12, **kw)
    t_dop = (time.perf_counter() - t0) / sub.size
    t0 = time.perf_counter()
    rk45 = zubov_values(system, x[sub], solver="scipy", method="RK45", rtol=1e-8, atol=1e-10, **kw)
    t_rk45 = (time.perf_counter() - t0) / sub.size
    ok = ref.V < 0.99
    # the subset's own batched time is not separable; compare per-point averages
    t_b = wall / args.n
    out = {
        "n_points": args.n,
        "D": args.D,
        "batched_wall_s": wall,
        "batched_seconds_per_point": t_b,
        "scipy_points": int(sub.size),
        "scipy_dop853_1e-12_seconds_per_point": t_dop,
        "scipy_rk45_same_tol_seconds_per_point": t_rk45,
        "speedup_vs_scipy_dop853_1e-12": t_dop / t_b,
        "speedup_vs_scipy_rk45_same_tol": t_rk45 / t_b,
        "subset_stable_fraction": float(ref.converged.mean()),
        "stable_fraction": float(fast.converged.mean()),
        "max_abs_dV_vs_dop853_where_V<0.99": float(np.abs(fast.V[sub] - ref.V)[ok].max()),
        "verdicts_agree": bool((fast.status[sub] == ref.status).all()),
        "rk45_verdicts_agree": bool((rk45.status == ref.status).all()),
    }
    return report(out, args.json, width=42)


if __name__ == "__main__":
    main()
