"""Fewer steps per NE39 (or WECC) sample: which pair and tolerances? (issue 25)

Runs the default engine (the compiled kernel) on the same states at paper settings with
each pair (``method``) and tolerance pair, and reports mean accepted steps per sample (all,
stable, unstable), CPU seconds, CPU us per sample-step and the accuracy bar against scipy
DOP853 at 1e-12 on a subset, half of it where V < 0.99 (max |dV| there, bar 1e-5; verdicts identical).
``--variants dop853:1e-8:1e-10,dopri5:1e-8:1e-10`` picks the rows. Writes
``benchmarks/results/ne39_steps.json`` unless ``--out`` says otherwise.

    nice -n 5 .venv/bin/python benchmarks/steps_ne39.py --n 1200 --n-ref 16
    nice -n 5 .venv/bin/python benchmarks/steps_ne39.py --system wecc --n 300 --n-ref 4 \
        --variants dop853:1e-8:1e-10,dopri5:1e-8:1e-10 --out benchmarks/results/wecc_steps.json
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
            ("tsit5", 1e-7, 1e-9), ("dopri5", 1e-6, 1e-8), ("dop853", 1e-8, 1e-10),
            ("dop853", 1e-7, 1e-9), ("dop853", 1e-6, 1e-8)]


def parse_variants(text: str) -> list[tuple[str, float, float]]:
    """``"dop853:1e-8:1e-10,dopri5:1e-7:1e-9"`` -> ``[("dop853", 1e-8, 1e-10), ...]``."""
    out = []
    for item in text.split(","):
        parts = item.split(":")
        if len(parts) != 3:
            raise SystemExit(f"--variants: {item!r} is not METHOD:RTOL:ATOL")
        out.append((parts[0], float(parts[1]), float(parts[2])))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1200)
    ap.add_argument("--n-ref", type=int, default=16)
    ap.add_argument("--system", default="ne39", choices=["ne39", "wecc"])
    ap.add_argument("--variants", default=None, help="METHOD:RTOL:ATOL,... (default: all)")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "ne39_steps.json"))
    a = ap.parse_args()
    variants = VARIANTS if a.variants is None else parse_variants(a.variants)
    s = load_system("ne39", stability="resync") if a.system == "ne39" else load_system("wecc")
    x = sample_box(s.region, a.n, seed=0)
    out = dict(system=a.system, n=a.n, n_ref=a.n_ref, load_start=os.getloadavg(),
               date=time.strftime("%Y-%m-%d %H:%M"), rows=[])
    results = []
    for method, rtol, atol in variants:
        zubov_values(s, x[:16], method=method, rtol=rtol, atol=atol, **KW)  # compile / load
        t0, c0 = time.perf_counter(), time.process_time()
        res = zubov_values(s, x, method=method, rtol=rtol, atol=atol, **KW)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        steps = float(res.n_steps.sum())
        row = dict(method=method, rtol=rtol, atol=atol, wall_s=wall, cpu_s=cpu,
                   mean_steps=steps / a.n, cpu_us_per_sample_step=1e6 * cpu / steps,
                   mean_steps_stable=float(res.n_steps[res.converged].mean()),
                   mean_steps_unstable=float(res.n_steps[~res.converged].mean()),
                   stable=float(res.converged.mean()), load=os.getloadavg())
        results.append(res)
        out["rows"].append(row)
        print(json.dumps(row), flush=True)
    # reference rows: random ones, at least half of them where the first variant has
    # V < 0.99 (WECC's first rows are all V = 1, which would test nothing)
    order = np.random.default_rng(1).permutation(a.n)
    low = order[results[0].V[order] < 0.99][: (a.n_ref + 1) // 2]
    rest = np.setdiff1d(order, low, assume_unique=True)[: a.n_ref - low.size]
    rows = np.sort(np.concatenate([low, rest]))
    t0 = time.perf_counter()
    ref = zubov_values(s, x[rows], solver="scipy", method="DOP853", rtol=1e-12, atol=1e-12, **KW)
    ok = ref.V < 0.99
    out.update(ref_rows=rows.tolist(), ref_V_below_099=int(ok.sum()),
               ref_s_per_state=(time.perf_counter() - t0) / rows.size)
    for row, res in zip(out["rows"], results):
        row.update(max_dV=float(np.abs(res.V[rows] - ref.V)[ok].max()) if ok.any() else None,
                   verdicts_agree=bool((res.converged[rows] == ref.converged).all()),
                   statuses_agree=bool((res.status[rows] == ref.status).all()))
        print(row["method"], row["rtol"], "max_dV", row["max_dV"], "verdicts",
              row["verdicts_agree"], flush=True)
    Path(a.out).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
