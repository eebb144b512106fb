"""One round of active learning for the NE39 classifier, against the same number of random labels.

``python experiments/ne39/active_learning.py --mode uncertain|random [--add 20000]``

Both modes draw a pool of 300,000 uniform states of R (seed 200) and add ``--add`` of them,
labelled stable / unstable by Algorithm 1 (M = 250, t_max = 2,000, as stage ``ne39``), to the
``ne39`` training set: ``uncertain`` takes those where the shipped classifier is least sure
(largest p (1 - p)), ``random`` the first ``--add`` of the pool. Then the shipped classifier's
network is retrained from scratch (``classifier_loss.fit``: trainer ``large``'s schedule, MSE on
the sigmoid as the app does) and scored on the validation set's uniform samples like
``classifier_scaling.py``. Labels are cached in ``outputs/active_learning/`` (a rerun reuses
them). Writes ``experiments/ne39/active_learning_<mode>.json``.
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
from zubov_exp.solvers import zubov_values

sys.path.insert(0, str(Path(__file__).parent))
from classifier_loss import fit, make_net, unstable_probability  # noqa: E402
from classifier_scaling import scores  # noqa: E402

DATA = REPO_ROOT / "outputs" / "datasets"
CACHE = REPO_ROOT / "outputs" / "active_learning"


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mode", choices=["uncertain", "random"], required=True)
    ap.add_argument("--add", type=int, default=20000)
    ap.add_argument("--pool", type=int, default=300000)
    ap.add_argument("--epochs", type=int, default=100)
    args = ap.parse_args()
    torch.manual_seed(0)
    torch.set_num_threads(1)
    system = load_system("ne39")
    shipped = load_model(REPO_ROOT / "models" / "ne39")
    pool = sample_box(system.region, args.pool, seed=200)
    if args.mode == "uncertain":
        p = shipped.unstable_score(pool)
        pick = np.argsort(-(p * (1 - p)))[: args.add]
    else:
        pick = np.arange(args.add)
    CACHE.mkdir(parents=True, exist_ok=True)
    cache = CACHE / f"{args.mode}_{args.add}_{args.pool}.npz"
    if cache.exists():
        new_x, new_y = np.load(cache)["x"], np.load(cache)["y"]
    else:
        new_x = pool[pick]
        res = zubov_values(system, new_x, M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0,
                           batch_size=5000, progress=True)
        new_y = (res.V >= 1).astype(np.float64)
        np.savez(cache, x=new_x, y=new_y)
    gen = json.loads((REPO_ROOT / "paper_figures/metrics/ne39/generate.json").read_text())
    tr, va = np.load(DATA / gen["train_file"]), np.load(DATA / gen["val_file"])
    x = torch.as_tensor(np.concatenate([tr["x"], new_x]))
    y = torch.as_tensor(np.concatenate([(tr["V"] >= 1).astype(np.float64), new_y]))
    xv = torch.as_tensor(va["x"])
    yv = torch.as_tensor((va["V"] >= 1).astype(np.float64))
    net = make_net(system)
    info = fit(net, x, y, xv, yv, epochs=args.epochs, log=lambda m: print(m, flush=True))
    samples = va["kind"] == 0
    unstable = va["V"][samples] >= 1
    p_ship = shipped.unstable_score(va["x"][samples])
    fu = float(np.mean(p_ship[~unstable] > shipped.theta))
    out = {"mode": args.mode, "added": int(len(new_y)), "added_unstable": int(new_y.sum()),
           "train_points": int(len(y)), **info,
           **scores(unstable_probability(net, va["x"][samples]), unstable, fu),
           "shipped": scores(p_ship, unstable, fu)}
    print(json.dumps(out, indent=2))
    (Path(__file__).parent / f"active_learning_{args.mode}.json").write_text(json.dumps(out, indent=2) + "\n")
    return out


if __name__ == "__main__":
    main()
