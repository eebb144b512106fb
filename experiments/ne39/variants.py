"""Quick variant study for Algorithm 2 on NE39: train one option on already generated data.

Usage (after ``python -m zubov_exp +experiment=ne39_recipe stages=[generate]``, and for the
larger training set ``+experiment=ne39 stages=[generate]``)::

    python experiments/ne39/variants.py VARIANT [--train FILE] [--epochs N]

VARIANT is a ``+``-joined list of options: ``angle`` (angle differences as inputs), ``trig``
((sin, cos) of angle differences), ``stableonly`` (train and score on V < 1 only),
``clf`` (a classifier of V = 1: sigmoid output, 0/1 labels), ``wide`` (6 x 128 SiLU residual).
The validation set is the paper-like one (6,000 trajectories, 4 points each). Prints one JSON
line with the validation RMSE (and, for ``clf``, accuracy and false-stable rates on the
uniform samples). The app's ``train``/``evaluate`` stages are the reproducible path; this is
for exploring options quickly.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from zubov_exp import load_system
from zubov_exp.metrics.regression import error_stats
from zubov_exp.models import NetworkConfig, TrainerConfig, train_model
from zubov_exp.paths import REPO_ROOT

DATA = REPO_ROOT / "outputs" / "datasets"


def main() -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("variant")
    ap.add_argument("--train", default=None, help="training .npz (default: the recipe's)")
    ap.add_argument("--val", default=None)
    ap.add_argument("--epochs", type=int, default=150)
    ap.add_argument("--out", default="/tmp/zubov_variants")
    args = ap.parse_args()
    opts = set(args.variant.split("+"))

    s = load_system("ne39")
    recipe = json.loads((REPO_ROOT / "paper_figures/metrics/ne39_recipe/generate.json").read_text())
    tr = dict(np.load(args.train or DATA / recipe["train_file"]))
    va = dict(np.load(args.val or DATA / recipe["val_file"]))
    net = dict(depth=16, width=40, activation="tanh")
    if "trig" in opts:
        net.update(input="angle_trig", angle_indices=list(range(1, 20, 2)))
    elif "angle" in opts:
        net.update(input="angle_diff", angle_indices=list(range(1, 20, 2)))
    if "wide" in opts:
        net.update(depth=6, width=128, activation="silu", residual=True)
    T = {k: tr[k] for k in ("x", "V", "kind")}
    V = {k: va[k] for k in ("x", "V", "kind")}
    if "stableonly" in opts:
        T = {k: v[T["V"] < 1] for k, v in T.items()}
        V = {k: v[V["V"] < 1] for k, v in V.items()}
    if "clf" in opts:
        T["V"] = (T["V"] >= 1).astype(float)
        V["V"] = (V["V"] >= 1).astype(float)
        net.update(output="sigmoid")
    trainer = TrainerConfig(lr=1e-3, max_epochs=args.epochs, batch_size=512,
                            early_stopping_patience=40, num_threads=1)
    t0 = time.time()
    model, h = train_model(T, V, network=NetworkConfig(**net), trainer=trainer,
                           region_low=s.region.low, region_high=s.region.high,
                           out_dir=f"{args.out}/{args.variant}_{len(T['V'])}", progress=False)
    p = model(V["x"])
    out = {"variant": args.variant, "n_train": int(len(T["V"])), "seconds": time.time() - t0,
           "epochs": h["epochs_run"], "best_epoch": h["best_epoch"]}
    out.update({k: v for k, v in error_stats(p, V["V"]).items() if k in ("rmse", "max_abs")})
    if "clf" in opts:
        y, u = V["V"] > 0.5, V["kind"] == 0
        for th in (0.5, 0.3, 0.1):
            out[f"acc_uniform_{th}"] = float(((p > th) == y)[u].mean())
            out[f"false_stable_{th}"] = float(((p <= th) & y).sum() / y.sum())
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
