"""Does an ensemble of NE39 classifiers see the shipped one's blind spots?

``python experiments/ne39/ensemble.py --train SEED [SEED ...]`` trains the shipped
classifier's network from scratch once per training seed on the ``ne39`` training set
(``classifier_loss.fit``, trainer ``large``'s schedule, MSE on the sigmoid as the app does) and
caches each member's scores on the validation set's uniform samples and on a pool of 100,000
unlabelled uniform states of R (``outputs/ensemble/``). Two processes with one thread each can
train disjoint seeds side by side.

``python experiments/ne39/ensemble.py --report`` combines the cached members:

* each member and the ensemble mean, scored like ``classifier_scaling.py`` (ROC AUC, false
  stable at the shipped classifier's false-unstable rate);
* the members' spread (standard deviation of p) as an uncertainty: how many of the unstable
  validation samples that the ensemble mean calls confidently stable (p < 0.05) it flags,
  against what uncertainty sampling's ``p (1 - p)`` of the mean flags at the same budget.

Writes ``experiments/ne39/ensemble.json``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

from zubov_exp import load_model, load_system
from zubov_exp.paths import REPO_ROOT
from zubov_exp.samplers import sample_box

sys.path.insert(0, str(Path(__file__).parent))
from classifier_common import MODEL, load_sets, operating_point, scores, unstable_labels, write_result  # noqa: E402
from classifier_loss import retrain, unstable_probability  # noqa: E402

CACHE = REPO_ROOT / "outputs" / "ensemble"
POOL_SEED, POOL_N = 300, 100_000
CONFIDENT = 0.05  #: mean score below this = called stable with confidence


def train(seeds: list[int], epochs: int) -> None:
    torch.set_num_threads(1)
    tr, va = load_sets("train", "val")
    shipped = load_model(MODEL)
    xs, _, _ = operating_point(shipped, va)
    pool = sample_box(load_system("ne39").region, POOL_N, seed=POOL_SEED)
    y = unstable_labels(tr)
    CACHE.mkdir(parents=True, exist_ok=True)
    for seed in seeds:
        out = CACHE / f"member_s{seed}_e{epochs}.npz"
        if out.exists():
            continue
        net, info = retrain(shipped, tr["x"], y, va, seed=seed, epochs=epochs,
                            log=lambda m: print(f"seed {seed}: {m}", flush=True))
        np.savez(out, val=unstable_probability(net, xs), pool=unstable_probability(net, pool),
                 best_epoch=info["best_epoch"], seconds=info["seconds"])


def report(epochs: int) -> dict:
    va, = load_sets("val")
    shipped = load_model(MODEL)
    _, unstable, ref = operating_point(shipped, va)
    fu = ref["false_unstable_target"]
    files = sorted(CACHE.glob(f"member_s*_e{epochs}.npz"))
    if len(files) < 2:
        raise SystemExit(f"need at least 2 cached members in {CACHE}, found {len(files)}: run --train first")
    members = [dict(np.load(f)) for f in files]
    pv = np.stack([m["val"] for m in members])
    pp = np.stack([m["pool"] for m in members])
    mean, spread = pv.mean(0), pv.std(0)
    rows = [{"member": f.stem, "best_epoch": int(m["best_epoch"]), **scores(m["val"], unstable, fu)}
            for f, m in zip(files, members)]
    blind = unstable & (mean < CONFIDENT)
    # a labelling budget of 6.7 % of the samples, the share of the pool that one round of
    # active learning labels (20,000 of 300,000)
    budget = int(round(len(mean) * 20_000 / 300_000))
    by_spread = np.argsort(-spread)[:budget]
    by_pq = np.argsort(-(mean * (1 - mean)))[:budget]
    out = {"members": rows, "n_members": len(members),
           "ensemble_mean": scores(mean, unstable, fu), "shipped": ref,
           "unstable_called_confidently_stable": int(blind.sum()),
           "confident_threshold": CONFIDENT, "budget": budget,
           "of_those_flagged_by_spread": int(blind[by_spread].sum()),
           "of_those_flagged_by_p(1-p)": int(blind[by_pq].sum()),
           "unstable_flagged_by_spread": int(unstable[by_spread].sum()),
           "unstable_flagged_by_p(1-p)": int(unstable[by_pq].sum()),
           "n_unstable": int(unstable.sum()),
           "pool_spread_quantiles": np.quantile(pp.std(0), [0.5, 0.9, 0.99]).tolist()}
    write_result("ensemble.json", out)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--train", type=int, nargs="+", metavar="SEED")
    ap.add_argument("--report", action="store_true")
    ap.add_argument("--epochs", type=int, default=100)
    args = ap.parse_args()
    if not args.train and not args.report:
        ap.error("give --train SEED [SEED ...] and/or --report")
    if args.train:
        train(args.train, args.epochs)
    if args.report:
        report(args.epochs)


if __name__ == "__main__":
    main()
