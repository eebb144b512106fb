"""Are the validation set's V = 1 labels real instability, or slow convergence?

``python experiments/ne39/label_check.py [--M 1e5] [--t-max 3000]`` takes the uniform
samples of the paper-like validation set whose Algorithm 1 label is V = 1 (z > M = 250),
reruns Algorithm 1 on them with a much larger M and time cap, and counts how many still have
not converged (a trajectory that keeps slipping poles: W = |f|^2 / 1000 stays positive, so
z grows without bound) and how many settle after all, with their I. A settled one with
I < 250 is a label that flips with the solver's step sequence (the validation run records
the trajectory at t_eval): the boundary is that sensitive. ~5 min on one core.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from zubov_exp import load_system
from zubov_exp.solvers import Status, zubov_values

sys.path.insert(0, str(Path(__file__).parent))
from classifier_common import load_sets  # noqa: E402


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--M", type=float, default=1e5)
    ap.add_argument("--t-max", type=float, default=3000.0)
    args = ap.parse_args()
    va, = load_sets("val")
    unstable = (va["kind"] == 0) & (va["V"] >= 1)
    res = zubov_values(load_system("ne39"), va["x"][unstable], M=args.M, alpha=0.08,
                       t_max=args.t_max, progress=True)
    counts = Counter(Status(s).name for s in res.status)
    settled = np.sort(res.I[res.converged])
    out = {"n_V_equal_1": int(unstable.sum()), "M": args.M, "t_max": args.t_max,
           "status": dict(counts), "settled_I": settled.tolist(),
           "settled_below_250": int((settled < 250).sum())}
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
