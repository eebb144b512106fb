"""Fewer steps per NE39 sample with the existing options? (issue 25, item 3)

Runs the default engine (the compiled kernel) on the same NE39 states at paper settings
with each pair (``method``) and tolerance pair, and reports mean accepted steps per sample,
CPU seconds, CPU us per sample-step and the accuracy bar against scipy DOP853 at 1e-12 on a
subset (max |dV| where V < 0.99, bar 1e-5; verdicts identical). Writes
``benchmarks/results/ne39_steps.json``.

    nice -n 5 .venv/bin/python benchmarks/steps_ne39.py --n 1200 --n-ref 16
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from zubov_exp import load_system, zubov_values
from zubov_exp.samplers import sample_box

KW = dict(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
VARIANTS = [("dopri5", 1e-8, 1e-10), ("tsit5", 1e-8, 1e-10), ("dopri5", 1e-7, 1e-9),
            ("tsit5", 1e-7, 1e-9), ("dopri5", 1e-6, 1e-8)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1200)
    ap.add_argument("--n-ref", type=int, default=16)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "ne39_steps.json"))
    a = ap.parse_args()
    s = load_system("ne39", stability="resync")
    x = sample_box(s.region, a.n, seed=0)
    rows = np.sort(np.random.default_rng(1).choice(a.n, size=a.n_ref, replace=False))
    ref = zubov_values(s, x[rows], solver="scipy", method="DOP853", rtol=1e-12, atol=1e-12, **KW)
    ok = ref.V < 0.99
    out = dict(n=a.n, n_ref=a.n_ref, load_start=os.getloadavg(), rows=[])
    for method, rtol, atol in VARIANTS:
        zubov_values(s, x[:16], method=method, rtol=rtol, atol=atol, **KW)  # compile / load
        t0, c0 = time.perf_counter(), time.process_time()
        res = zubov_values(s, x, method=method, rtol=rtol, atol=atol, **KW)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        steps = float(res.n_steps.sum())
        row = dict(method=method, rtol=rtol, atol=atol, wall_s=wall, cpu_s=cpu,
                   mean_steps=steps / a.n, cpu_us_per_sample_step=1e6 * cpu / steps,
                   max_dV=float(np.abs(res.V[rows] - ref.V)[ok].max()),
                   verdicts_agree=bool((res.converged[rows] == ref.converged).all()),
                   load=os.getloadavg())
        out["rows"].append(row)
        print(json.dumps(row), flush=True)
    Path(a.out).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
