"""Flow augmentation for the NE39 classifier: points a short time along every labelled trajectory.

``python experiments/ne39/flow_augment.py [--times 0.1 0.25 0.5 1] [--which both|unstable]
[--seed S] [--epochs 100]``

The verdict is invariant along a trajectory (the DOA and its complement are invariant sets),
so every sample of the ``ne39`` training set whose verdict Algorithm 1 gave -- the 30,000
uniform samples and the 80,000 bisection points -- labels ``x(t)`` for every ``t`` as well.
The training set already holds points along the *stable* trajectories (chosen to spread V,
so mostly late, far from the boundary); the classifier's positives are only the 32,670
unstable samples. This study integrates those 110,000 states for the ``--times`` (seconds)
and adds ``x(t)`` with the trajectory's verdict: early points stay near the boundary, where
the classifier needs data, and cost a short integration instead of a full Algorithm 1 run.
``--which unstable`` adds only the points of unstable trajectories.

The shipped classifier's network is retrained from scratch on the training set plus these
points (``classifier_loss.fit``, trainer ``large``'s schedule) and scored on the validation
set's uniform samples like ``classifier_scaling.py``. The points are cached in
``outputs/flow_augment/``. Writes ``experiments/ne39/flow_augment_<which>_<times>_s<seed>.json``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

from zubov_exp import load_model, load_system
from zubov_exp.paths import REPO_ROOT
from zubov_exp.solvers import zubov_values

sys.path.insert(0, str(Path(__file__).parent))
from classifier_common import (  # noqa: E402
    MODEL, load_sets, operating_point, scores, unstable_labels, write_result)
from classifier_loss import retrain, unstable_probability  # noqa: E402

CACHE = REPO_ROOT / "outputs" / "flow_augment"
LABELLED = (0, 3)  #: rows with their own Algorithm 1 verdict: samples of S_0, bisection points


def flow_points(system, x0: np.ndarray, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``x(t)`` for every row of ``x0`` and every ``t`` of ``times`` (rows that stopped earlier
    are dropped); returns the points and the index of the row each came from."""
    t_end = float(times[-1])
    res = zubov_values(system, x0, M=1e12, t_max=t_end, dT=t_end, t_eval=times,
                       batch_size=10000, progress=True)
    xe = res.x_eval.reshape(-1, x0.shape[1])
    src = np.repeat(np.arange(len(x0)), len(times))
    ok = np.all(np.isfinite(xe), axis=1)
    return xe[ok], src[ok]


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--times", type=float, nargs="+", default=[0.1, 0.25, 0.5, 1.0])
    ap.add_argument("--which", choices=["both", "unstable"], default="both")
    ap.add_argument("--epochs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    times = np.array(sorted(args.times))
    if times[0] <= 0:
        raise SystemExit(f"--times must be positive, got {args.times}")
    torch.set_num_threads(1)
    tr, va = load_sets("train", "val")
    shipped = load_model(MODEL)
    labelled = np.isin(tr["kind"], LABELLED)
    x0, y0 = tr["x"][labelled], unstable_labels(tr)[labelled]
    tag = "_".join(f"{t:g}" for t in times)
    CACHE.mkdir(parents=True, exist_ok=True)
    cache = CACHE / f"{tr['x'].shape[0]}_{tag}.npz"
    if cache.exists():
        c = np.load(cache)
        xa, src, flow_s = c["x"], c["src"], float(c["seconds"])
    else:
        t0 = time.perf_counter()
        xa, src = flow_points(load_system("ne39"), x0, times)
        flow_s = time.perf_counter() - t0
        np.savez(cache, x=xa, src=src, seconds=flow_s)
    ya = y0[src]
    if args.which == "unstable":
        xa, ya = xa[ya == 1], ya[ya == 1]
    y = np.concatenate([unstable_labels(tr), ya])
    net, info = retrain(shipped, np.concatenate([tr["x"], xa]), y, va, seed=args.seed,
                        epochs=args.epochs)
    xs, unstable, ref = operating_point(shipped, va)
    out = {"times": times.tolist(), "which": args.which, "seed": args.seed,
           "epochs": args.epochs, "flow_seconds": flow_s, "added": int(len(ya)),
           "added_unstable": int(ya.sum()), "train_points": int(len(y)), **info,
           **scores(unstable_probability(net, xs), unstable, ref["false_unstable_target"]),
           "shipped": ref}
    write_result(f"flow_augment_{args.which}_{tag}_s{args.seed}.json", out)
    return out


if __name__ == "__main__":
    main()
