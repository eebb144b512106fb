"""Does the classifier's loss matter? MSE on a sigmoid output (what ships) against BCE.

``python experiments/ne39/classifier_loss.py --loss bce [--pos-weight 3] [--epochs 100]``
trains the shipped classifier's network (16 x 40 tanh, ``angle_trig`` inputs) on the
``ne39`` training set with the same schedule as trainer ``large`` (Adam 2e-3, cosine to
1e-5, batch 1024, the best epoch on the validation loss kept) but with binary cross-entropy
on the logit (``--pos-weight`` weighs the unstable class), and scores it like
``classifier_scaling.py`` on the validation set's uniform samples: ROC AUC, false stable /
false unstable at 0.5, false stable at the shipped classifier's false-unstable rate.
A plain torch loop (a study, not a new option): the app's trainer knows MSE and L1 only.
Writes ``experiments/ne39/classifier_loss_<loss>_pw<w>.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
import torch

from zubov_exp import load_model
from zubov_exp.models.network import ZubovNet

sys.path.insert(0, str(Path(__file__).parent))
from classifier_common import MODEL, load_sets, operating_point, scores, unstable_labels, write_result  # noqa: E402


def make_net(shipped) -> ZubovNet:
    """A fresh net of the shipped classifier's architecture and input box, logit output."""
    clf = shipped.classifier
    return ZubovNet(clf.dim, dataclasses.replace(clf.network, output="linear"),
                    clf.region_low, clf.region_high)


def fit(net, x, y, xv, yv, *, loss: str = "mse", pos_weight: float = 1.0, epochs: int = 100,
        log=print) -> dict:
    """Trainer ``large``'s schedule in a plain loop; keeps the best epoch on the validation loss.

    ``loss`` "bce" is cross-entropy on the logit, "mse" the squared error of the sigmoid (what
    the app does); ``pos_weight`` weighs the unstable class (label 1).
    """
    pw = torch.tensor(pos_weight, dtype=torch.float64)

    def loss_fn(logit, target):
        if loss == "bce":
            return torch.nn.functional.binary_cross_entropy_with_logits(logit, target, pos_weight=pw)
        w = 1.0 + (pw - 1.0) * target
        return (w * (torch.sigmoid(logit) - target) ** 2).mean()

    opt = torch.optim.Adam(net.parameters(), lr=2e-3)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=epochs, eta_min=1e-5)
    best, best_state, history = np.inf, None, []
    t0 = time.perf_counter()
    for epoch in range(epochs):
        net.train()
        for idx in torch.randperm(len(y)).split(1024):
            opt.zero_grad()
            loss_fn(net(x[idx]).squeeze(-1), y[idx]).backward()
            opt.step()
        sched.step()
        net.eval()
        with torch.no_grad():
            val = float(loss_fn(net(xv).squeeze(-1), yv))
        history.append(val)
        if val < best:
            best, best_state = val, {k: v.clone() for k, v in net.state_dict().items()}
        log(f"epoch {epoch + 1}/{epochs}: val loss {val:.5f} (best {best:.5f}), "
            f"{time.perf_counter() - t0:.0f} s")
    net.load_state_dict(best_state)
    return {"best_epoch": int(np.argmin(history)) + 1, "seconds": time.perf_counter() - t0}


def retrain(shipped, x: np.ndarray, y: np.ndarray, va: dict, *, seed: int, epochs: int,
            log=None, **fit_kw) -> tuple[ZubovNet, dict]:
    """A fresh net of the shipped classifier's architecture (:func:`make_net`, seeded by
    ``seed``) trained by :func:`fit` on ``(x, y)``, the validation set ``va`` choosing its epoch."""
    torch.manual_seed(seed)
    net = make_net(shipped)
    info = fit(net, torch.as_tensor(x), torch.as_tensor(y), torch.as_tensor(va["x"]),
               torch.as_tensor(unstable_labels(va)), epochs=epochs,
               log=log or (lambda m: print(m, flush=True)), **fit_kw)
    return net, info


def unstable_probability(net, x) -> np.ndarray:
    with torch.no_grad():
        return torch.sigmoid(net(torch.as_tensor(x)).squeeze(-1)).numpy()


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loss", choices=["bce", "mse"], default="bce")
    ap.add_argument("--pos-weight", type=float, default=1.0)
    ap.add_argument("--epochs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    tr, va = load_sets("train", "val")
    shipped = load_model(MODEL)  # before seeding: loading draws initial weights too
    net, info = retrain(shipped, tr["x"], unstable_labels(tr), va, seed=args.seed, epochs=args.epochs,
                        loss=args.loss, pos_weight=args.pos_weight)
    xs, unstable, ref = operating_point(shipped, va)
    out = {"loss": args.loss, "pos_weight": args.pos_weight, "epochs": args.epochs, **info,
           "train_points": int(len(tr["x"])),
           **scores(unstable_probability(net, xs), unstable, ref["false_unstable_target"]),
           "shipped": ref}
    write_result(f"classifier_loss_{args.loss}_pw{args.pos_weight:g}.json", out)
    return out


if __name__ == "__main__":
    main()
