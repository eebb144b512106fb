"""Where Algorithm 1's time goes on NE39 (issue 13): per loop iteration, or per sample?

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/profile_ne39.py [--n 12000 3000] [--stability resync]

The batched loop runs until its last sample finishes, every iteration on the samples still
active. Its cost is modelled as ``T = a * iterations + b * sample_steps``: ``a`` is what an
iteration costs whatever its batch (dispatching some 60 small torch ops), ``b`` what each
active sample adds (the arithmetic). Both are fitted from runs of the same states at two batch
sizes (least squares over the sizes given; exact for two), then the time is split into the
bulk and the tail, the iterations with fewer than 10 % of the samples still active (about the
unstable share of R), from each sample's accepted-step count (``ZubovResult.n_steps``; the
active count at iteration k is the number of samples with more than k steps, rejected steps
aside). Prints one JSON object and
writes it with ``--out``. A cProfile of the largest run (``--cprofile``) lists the torch
calls that take the time.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import time
from pathlib import Path

import numpy as np
import torch

from zubov_exp import load_system, zubov_values
from zubov_exp.samplers import sample_box

KW = dict(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)  # the paper's, as benchmarks/test_ne39.py
TAIL = 0.10


def active_profile(steps: np.ndarray) -> np.ndarray:
    """Samples active at each iteration k = 0 .. max(steps) - 1 (those with > k steps)."""
    counts = np.bincount(steps, minlength=int(steps.max()) + 1)
    return steps.size - np.cumsum(counts)[:-1]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[12000, 3000])
    ap.add_argument("--stability", default="resync")
    ap.add_argument("--cprofile", action="store_true")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    system = load_system("ne39", stability=args.stability)
    x = sample_box(system.region, max(args.n), seed=0)
    runs = []
    for n in sorted(args.n, reverse=True):
        prof = cProfile.Profile() if args.cprofile and n == max(args.n) else None
        t0 = time.perf_counter()
        if prof:
            prof.enable()
        res = zubov_values(system, x[:n], **KW)
        if prof:
            prof.disable()
        sec = time.perf_counter() - t0
        steps = np.asarray(res.n_steps, dtype=np.int64)
        act = active_profile(steps)
        runs.append({"n": n, "seconds": sec, "iterations": int(act.size), "sample_steps": int(act.sum()),
                     "tail_iterations": int((act < TAIL * n).sum()),
                     "tail_sample_steps": int(act[act < TAIL * n].sum()),
                     "median_steps": float(np.median(steps)), "max_steps": int(steps.max()),
                     "unstable": int((~res.converged).sum())})
        if prof:
            s = io.StringIO()
            pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(15)
            cprofile_text = s.getvalue()
    A = np.array([[r["iterations"], r["sample_steps"]] for r in runs], dtype=float)
    T = np.array([r["seconds"] for r in runs])
    (a, b), *_ = np.linalg.lstsq(A, T, rcond=None)
    big = runs[0]
    split = {
        "per_iteration_s": float(a), "per_sample_step_s": float(b),
        "dispatch_share": float(a * big["iterations"] / big["seconds"]),
        "arithmetic_share": float(b * big["sample_steps"] / big["seconds"]),
        "tail_share": float((a * big["tail_iterations"] + b * big["tail_sample_steps"]) / big["seconds"]),
        "tail_iteration_share": big["tail_iterations"] / big["iterations"],
    }
    out = {"stability": args.stability, "settings": KW, "threads": 1, "runs": runs, "model": split}
    print(json.dumps(out, indent=1))
    if args.cprofile:
        print(cprofile_text)
    if args.out:
        args.out.write_text(json.dumps(out, indent=1) + "\n")
    return out


if __name__ == "__main__":
    main()
