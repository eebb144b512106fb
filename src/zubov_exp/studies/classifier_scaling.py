"""How the stable/unstable classifier of ``ne39`` improves with training data.

``python -m zubov_exp.studies.classifier_scaling [--fraction 0.25 --fraction 0.5 ...]
[--experiment ne39_noslip]``
(stage ``study_classifier_scaling``; default fractions 0.25 and 0.5) trains the shipped
classifier (``models/ne39/classifier``: same network, trainer ``large``)
on a random fraction of the ``ne39`` training set (rows drawn without replacement, the same
number of optimiser steps as the full run: ``max_epochs / fraction``), and scores it with
the shipped one on the uniform samples of the paper-like validation set: ROC AUC, false
stable / false unstable at theta = 0.5, and the false-stable rate at the shipped
classifier's false-unstable rate. The question it answers: how much more data would the
classifier need to call fewer than 1 % of the unstable samples stable.
Needs ``+experiment=ne39 stages=[generate]`` first (the data sets in ``outputs/datasets/``).
``--experiment ne39_noslip`` (stage ``study_classifier_scaling_ne39_noslip``) does the same for
that experiment's data sets and ``models/ne39_noslip``, written as
``classifier_scaling_ne39_noslip.json``.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from zubov_exp.models import TrainerConfig, load_model, train_model
from zubov_exp.studies.common import (
    EXPERIMENT,
    experiment_of,
    experiment_option,
    load_sets,
    model_path,
    operating_point,
    parser,
    scores,
    write_result,
)

FRACTIONS = (0.25, 0.5)


def main(argv: list[str] | None = None) -> list[dict]:
    ap = parser(__doc__)
    ap.add_argument("--fraction", type=float, action="append", default=None,
                    help=f"fraction of the training set (repeatable; default {list(FRACTIONS)})")
    experiment_option(ap)
    args = ap.parse_args(argv)
    fractions = args.fraction or list(FRACTIONS)
    experiment = experiment_of(args)
    name = "classifier_scaling" if experiment == EXPERIMENT else f"classifier_scaling_{experiment}"
    tr, va = load_sets(args, "train", "val")
    shipped = load_model(model_path(args))
    clf0 = shipped.classifier  # retrained with its own network, trainer and input box
    base = TrainerConfig(**clf0.trainer)
    xs, unstable, ref = operating_point(shipped, va)
    fu = ref["false_unstable_target"]
    rows = [{"fraction": 1.0, "train_points": len(tr["V"]), "seconds": None, **ref}]
    label = lambda d: {"x": d["x"], "V": (d["V"] >= 1).astype(np.float64), "kind": d["kind"]}  # noqa: E731
    for frac in fractions:
        rng = np.random.default_rng(0)
        idx = np.sort(rng.choice(len(tr["V"]), size=int(round(frac * len(tr["V"]))), replace=False))
        sub = {k: v[idx] for k, v in tr.items()}
        trainer = dataclasses.replace(base, max_epochs=int(round(base.max_epochs / frac)),
                                      early_stopping_patience=int(round(base.early_stopping_patience / frac)))
        t0 = time.perf_counter()
        clf, _ = train_model(label(sub), label(va), network=clf0.network, trainer=trainer,
                             region_low=clf0.region_low, region_high=clf0.region_high,
                             out_dir=args.outputs / "studies" / name / f"f{frac:g}", progress=False)
        rows.append({"fraction": frac, "train_points": len(idx), "seconds": time.perf_counter() - t0,
                     **scores(clf(xs), unstable, fu)})
    rows.sort(key=lambda r: r["fraction"])
    print(f"validation uniform samples: {unstable.sum()} unstable, {(~unstable).sum()} stable")
    print("fraction  points   AUC      FS@0.5  FU@0.5  FS@FU=%.4f" % fu)
    for r in rows:
        print(f"{r['fraction']:<8g}  {r['train_points']:<7d}  {r['auc']:.5f}  {r['false_stable_at_0.5']:.4f}"
              f"  {r['false_unstable_at_0.5']:.4f}  {r['false_stable_at_target']:.4f}")
    if len(rows) >= 2:
        n = np.log([r["train_points"] for r in rows])
        b, a = np.polyfit(n, np.log([max(r["false_stable_at_target"], 1e-4) for r in rows]), 1)
        need = float(np.exp((np.log(0.01) - a) / b)) if b < 0 else float("inf")
        print(f"log-log slope of FS at fixed FU vs training points: {b:.3f}; "
              f"FS = 1 % extrapolates to {need:.3g} points")
        rows.append({"fit_slope": float(b), "points_for_1pct": need})
    write_result(args, name, rows)
    return rows


if __name__ == "__main__":
    main()
