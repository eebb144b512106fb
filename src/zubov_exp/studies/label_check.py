"""Are the validation set's V = 1 labels real instability, or slow convergence?

``python -m zubov_exp.studies.label_check [--M 1e5] [--t-max 3000]`` (stage
``study_label_check``, ~18 min on one core: 1,053 s measured with one torch thread) takes the
uniform samples of the paper-like validation set whose Algorithm 1 label is V = 1 (z > M =
250), reruns Algorithm 1 on them with a much larger M and time cap, and counts how many still
have not converged (a trajectory that keeps slipping poles: W = |f|^2 / 1000 stays positive,
so z grows without bound) and how many settle after all, with their I. A settled one with
I < 250 is a label that flips with the solver's step sequence (the validation run records the
trajectory at t_eval): the boundary is that sensitive. Writes ``paper_figures/metrics/studies/label_check.json``.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np
import torch

from zubov_exp.solvers import Status, zubov_values
from zubov_exp.studies.common import SYSTEM, load_sets, parser, uniform_samples, write_result
from zubov_exp.systems import load_system


def main(argv: list[str] | None = None) -> dict:
    ap = parser(__doc__)
    ap.add_argument("--M", type=float, default=1e5)
    ap.add_argument("--t-max", type=float, default=3000.0)
    args = ap.parse_args(argv)
    # one torch thread: Algorithm 1's small per-step ops wait for the second core whenever
    # another job holds it (475 NE39 samples to t = 20 beside two other jobs: 30-34 s with one
    # thread, 115-175 s with two)
    torch.set_num_threads(1)
    va, = load_sets(args, "val")
    x, unstable = uniform_samples(va)
    t0 = time.perf_counter()
    res = zubov_values(load_system(SYSTEM), x[unstable], M=args.M, alpha=0.08,
                       t_max=args.t_max, progress=True)
    counts = Counter(Status(s).name for s in res.status)
    settled = np.sort(res.I[res.converged])
    out = {"n_V_equal_1": int(unstable.sum()), "M": args.M, "t_max": args.t_max,
           "status": dict(sorted(counts.items())), "settled_I": settled.tolist(),
           "settled_below_250": int((settled < 250).sum()), "seconds": time.perf_counter() - t0}
    write_result(args, "label_check", out)
    return out


if __name__ == "__main__":
    main()
