"""Benchmark: V_NN on 100,000 NE39 states vs Algorithm 1 (batched) on a subset of them.

Both run in this process on the same uniform samples of R; Algorithm 1's time per point is
measured on ``--n-alg1`` of them (its cost does not depend on the batch size once the batch
is large). Run: ``.venv/bin/python benchmarks/bench_inference.py [--model models/ne39]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from _report import report

from zubov_exp import load_model, load_system, zubov_values
from zubov_exp.samplers import sample_box


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="models/ne39")
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--n-alg1", type=int, default=2000)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    model = load_model(args.model)
    system = load_system("ne39")
    x = sample_box(system.region, args.n, seed=42)
    model(x[:100])  # warm-up
    t0 = time.perf_counter()
    V_nn = model(x)
    t_nn = (time.perf_counter() - t0) / args.n
    sub = x[: args.n_alg1]
    t0 = time.perf_counter()
    res = zubov_values(system, sub, M=getattr(model, "M", None) or 250.0, alpha=getattr(model, "alpha", None), t_max=2000.0)
    t_alg1 = (time.perf_counter() - t0) / len(sub)
    out = {
        "n_nn": args.n, "n_alg1": len(sub),
        "nn_seconds_per_point": t_nn, "alg1_seconds_per_point": t_alg1,
        "speedup": t_alg1 / t_nn,
        "rmse_on_subset": float(np.sqrt(np.mean((V_nn[: len(sub)] - res.V) ** 2))),
    }
    return report(out, args.json, width=24)


if __name__ == "__main__":
    main()
