"""Labels around the classifier's known mistakes: can they reach its confident blind spots?

``python experiments/ne39/error_densify.py [--per-error 33] [--sigma 0.05] [--seed S]``

Uncertainty sampling never picks the samples that the classifier gets wrong with confidence
(``active_learning.py``), and an ensemble's spread does not flag them (``ensemble.py``). A
labelled probe set does: this study takes the 20,000 random labelled states of
``active_learning.py --mode random`` (its cache in ``outputs/active_learning/``; run that first),
finds those that the shipped classifier gets wrong at its threshold, and labels
``--per-error`` Gaussian perturbations around each of them (standard deviation ``--sigma``
times the half-width of R in every coordinate, clipped to R) with Algorithm 1, exactly as the
shipped data were labelled. The classifier is retrained from scratch on the training set plus
the probes plus those labels (``classifier_loss.fit``) and scored like ``classifier_scaling.py``.
Compare ``active_learning.py``: the probes alone, and two rounds of uncertainty sampling, both
with about as many labels. The new labels are cached in ``outputs/error_densify/``. Writes
``experiments/ne39/error_densify_n<per-error>_sig<sigma>_s<seed>.json``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

from zubov_exp import load_model, load_system
from zubov_exp.paths import REPO_ROOT

sys.path.insert(0, str(Path(__file__).parent))
from active_learning import CACHE as PROBE_CACHE  # noqa: E402
from classifier_common import (  # noqa: E402
    MODEL, label_verdicts, load_sets, operating_point, scores, unstable_labels, write_result)
from classifier_loss import retrain, unstable_probability  # noqa: E402

CACHE = REPO_ROOT / "outputs" / "error_densify"
PERTURB_SEED = 400


def perturb(centres: np.ndarray, per: int, sigma: float, low: np.ndarray, high: np.ndarray,
            seed: int) -> np.ndarray:
    """``per`` Gaussian perturbations of each centre (sd ``sigma`` x half-width), clipped to R."""
    rng = np.random.default_rng(seed)
    half = (high - low) / 2.0
    x = np.repeat(centres, per, axis=0) + rng.standard_normal((len(centres) * per, centres.shape[1])) * sigma * half
    return np.clip(x, low, high)


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-error", type=int, default=33)
    ap.add_argument("--sigma", type=float, default=0.05)
    ap.add_argument("--epochs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0, help="training seed")
    args = ap.parse_args()
    if args.per_error < 1 or not args.sigma > 0:
        raise SystemExit(f"--per-error must be >= 1 and --sigma > 0, got {args.per_error}, {args.sigma}")
    probe_file = PROBE_CACHE / "random_20000_300000.npz"
    if not probe_file.exists():
        raise SystemExit(f"{probe_file} missing: run active_learning.py --mode random first")
    torch.set_num_threads(1)
    system = load_system("ne39")
    shipped = load_model(MODEL)
    probes = np.load(probe_file)
    px, py = probes["x"], probes["y"]
    wrong = (shipped.unstable_score(px) > shipped.theta) != (py == 1)
    CACHE.mkdir(parents=True, exist_ok=True)
    cache = CACHE / f"n{args.per_error}_sig{args.sigma:g}.npz"
    if cache.exists():
        c = np.load(cache)
        nx, ny = c["x"], c["y"]
    else:
        nx = perturb(px[wrong], args.per_error, args.sigma, system.region.low, system.region.high,
                     PERTURB_SEED)
        ny = label_verdicts(system, nx)
        np.savez(cache, x=nx, y=ny)
    tr, va = load_sets("train", "val")
    xs, unstable, ref = operating_point(shipped, va)
    y = np.concatenate([unstable_labels(tr), py, ny])
    net, info = retrain(shipped, np.concatenate([tr["x"], px, nx]), y, va, seed=args.seed,
                        epochs=args.epochs)
    centre_unstable = np.repeat(py[wrong], args.per_error)
    out = {"per_error": args.per_error, "sigma": args.sigma, "seed": args.seed,
           "probes": int(len(py)), "probes_wrong": int(wrong.sum()),
           "probes_wrong_unstable": int((wrong & (py == 1)).sum()),
           "added": int(len(ny)), "added_unstable": int(ny.sum()),
           "added_same_label_as_centre": float(np.mean(ny == centre_unstable)),
           "train_points": int(len(y)), **info,
           **scores(unstable_probability(net, xs), unstable, ref["false_unstable_target"]),
           "shipped": ref}
    write_result(f"error_densify_n{args.per_error}_sig{args.sigma:g}_s{args.seed}.json", out)
    return out


if __name__ == "__main__":
    main()
