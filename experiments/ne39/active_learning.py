"""One round of active learning for the NE39 classifier, against the same number of random labels.

``python experiments/ne39/active_learning.py --mode uncertain|random [--add 20000] [--rounds R] [--seed S]``

Both modes draw a pool of 300,000 uniform states of R (seed 200) and add ``--add`` of them,
labelled stable / unstable by Algorithm 1 (M = 250, t_max = 2,000, as stage ``ne39``), to the
``ne39`` training set: ``uncertain`` takes those where the shipped classifier is least sure
(largest p (1 - p)), ``random`` the first ``--add`` of the pool. Then the shipped classifier's
network is retrained from scratch (``classifier_loss.fit``: trainer ``large``'s schedule, MSE on
the sigmoid as the app does) and scored on the validation set's uniform samples like
``classifier_scaling.py``. ``--rounds R`` repeats it: each round scores what is left of the
pool with the classifier just trained and adds ``--add`` more labels. Labels are cached in
``outputs/active_learning/`` (a rerun reuses them). Writes
``experiments/ne39/active_learning_<mode>_s<seed>_r<rounds>.json`` (round 0 = the shipped one).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

from zubov_exp import load_model, load_system
from zubov_exp.paths import REPO_ROOT
from zubov_exp.samplers import sample_box

sys.path.insert(0, str(Path(__file__).parent))
from classifier_common import (  # noqa: E402
    MODEL, label_verdicts, load_sets, operating_point, scores, unstable_labels, write_result)
from classifier_loss import retrain, unstable_probability  # noqa: E402

CACHE = REPO_ROOT / "outputs" / "active_learning"


def main() -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mode", choices=["uncertain", "random"], required=True)
    ap.add_argument("--add", type=int, default=20000)
    ap.add_argument("--pool", type=int, default=300000)
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--epochs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0, help="training seed (the pool is fixed)")
    args = ap.parse_args()
    torch.set_num_threads(1)
    system = load_system("ne39")
    shipped = load_model(MODEL)
    pool = sample_box(system.region, args.pool, seed=200)
    tr, va = load_sets("train", "val")
    xs, unstable, ref = operating_point(shipped, va)
    fu = ref["false_unstable_target"]
    CACHE.mkdir(parents=True, exist_ok=True)
    score_pool = shipped.unstable_score
    taken = np.zeros(len(pool), dtype=bool)
    added_x, added_y, rows = [], [], [{"round": 0, "added": 0, **ref}]
    for r in range(1, args.rounds + 1):
        free = np.nonzero(~taken)[0]
        if args.mode == "uncertain":
            p = score_pool(pool[free])
            pick = free[np.argsort(-(p * (1 - p)))[: args.add]]
        else:
            pick = free[: args.add]
        taken[pick] = True
        tag = f"{args.mode}_{args.add}_{args.pool}"
        if r > 1:  # later uncertain rounds depend on the last model, hence on the training seed
            tag += f"_r{r}" + (f"_s{args.seed}" if args.mode == "uncertain" else "")
        cache = CACHE / f"{tag}.npz"
        if cache.exists():
            new_y = np.load(cache)["y"]
        else:
            new_y = label_verdicts(system, pool[pick])
            np.savez(cache, x=pool[pick], y=new_y)
        added_x.append(pool[pick])
        added_y.append(new_y)
        y = np.concatenate([unstable_labels(tr), *added_y])
        net, info = retrain(shipped, np.concatenate([tr["x"], *added_x]), y, va, seed=args.seed,
                            epochs=args.epochs)
        rows.append({"round": r, "added": int(sum(len(a) for a in added_y)),
                     "added_unstable": int(sum(a.sum() for a in added_y)), "train_points": int(len(y)),
                     **info, **scores(unstable_probability(net, xs), unstable, fu)})
        print(json.dumps(rows[-1]), flush=True)
        score_pool = lambda z, net=net: unstable_probability(net, z)  # noqa: E731
    write_result(f"active_learning_{args.mode}_s{args.seed}_r{args.rounds}.json",
                 {"mode": args.mode, "seed": args.seed, "rounds": rows})
    return rows


if __name__ == "__main__":
    main()
