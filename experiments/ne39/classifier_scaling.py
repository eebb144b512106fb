"""How the stable/unstable classifier of ``ne39`` improves with training data.

``python experiments/ne39/classifier_scaling.py --fraction 0.25 [--fraction 0.5 ...]``
trains the shipped classifier (``models/ne39/classifier``: same network, trainer ``large``)
on a random fraction of the ``ne39`` training set (rows drawn without replacement, the same
number of optimiser steps as the full run: ``max_epochs / fraction``), and scores it with
the shipped one on the uniform samples of the paper-like validation set: ROC AUC, false
stable / false unstable at theta = 0.5, and the false-stable rate at the shipped
classifier's false-unstable rate. The question it answers: how much more data would the
classifier need to call fewer than 1 % of the unstable samples stable.
Needs ``+experiment=ne39 stages=[generate]`` first (the data sets in ``outputs/datasets/``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np
from omegaconf import OmegaConf
from scipy.stats import rankdata

from zubov_exp import load_model, load_system
from zubov_exp.models import NetworkConfig, TrainerConfig, train_model
from zubov_exp.paths import CONF_DIR, REPO_ROOT

DATA = REPO_ROOT / "outputs" / "datasets"


def roc_auc(score_pos: np.ndarray, score_neg: np.ndarray) -> float:
    """P(score of a random positive > score of a random negative) (Mann-Whitney U / n1 n0)."""
    r = rankdata(np.concatenate([score_pos, score_neg]))
    n1, n0 = len(score_pos), len(score_neg)
    return float((r[:n1].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


def scores(p_unstable: np.ndarray, unstable: np.ndarray, fu_target: float) -> dict:
    """Verdict errors of ``p > theta`` = unstable, at 0.5 and at a given false-unstable rate."""
    pu, ps = p_unstable[unstable], p_unstable[~unstable]
    theta_fu = float(np.quantile(ps, 1.0 - fu_target))  # this fraction of stable points above it
    return {"auc": roc_auc(pu, ps),
            "false_stable_at_0.5": float(np.mean(pu <= 0.5)),
            "false_unstable_at_0.5": float(np.mean(ps > 0.5)),
            "false_unstable_target": fu_target,
            "false_stable_at_target": float(np.mean(pu <= theta_fu))}


def main() -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fraction", type=float, action="append", default=[])
    ap.add_argument("--model", default=str(REPO_ROOT / "models" / "ne39"))
    ap.add_argument("--out", default=str(REPO_ROOT / "outputs" / "classifier_scaling"))
    args = ap.parse_args()
    gen = json.loads((REPO_ROOT / "paper_figures/metrics/ne39/generate.json").read_text())
    tr = dict(np.load(DATA / gen["train_file"]))
    va = dict(np.load(DATA / gen["val_file"]))
    shipped = load_model(args.model)
    cfg = OmegaConf.load(f"{args.model}/config.yaml")
    system = load_system("ne39")
    clf_name = cfg.model.get("classifier_network") or cfg.network.name
    net = NetworkConfig(**OmegaConf.to_container(OmegaConf.load(CONF_DIR / "network" / f"{clf_name}.yaml")))
    net = dataclasses.replace(net, output="sigmoid")
    base = TrainerConfig(**OmegaConf.to_container(cfg.trainer))
    samples = va["kind"] == 0
    xs, unstable = va["x"][samples], va["V"][samples] >= 1
    p_full = shipped.unstable_score(xs)
    ref = scores(p_full, unstable, float(np.mean(p_full[~unstable] > shipped.theta)))
    fu = ref["false_unstable_target"]
    rows = [{"fraction": 1.0, "train_points": len(tr["V"]), "seconds": None, **ref}]
    label = lambda d: {"x": d["x"], "V": (d["V"] >= 1).astype(np.float64), "kind": d["kind"]}  # noqa: E731
    for frac in args.fraction:
        rng = np.random.default_rng(0)
        idx = np.sort(rng.choice(len(tr["V"]), size=int(round(frac * len(tr["V"]))), replace=False))
        sub = {k: v[idx] for k, v in tr.items()}
        trainer = dataclasses.replace(base, max_epochs=int(round(base.max_epochs / frac)),
                                      early_stopping_patience=int(round(base.early_stopping_patience / frac)))
        t0 = time.perf_counter()
        clf, _ = train_model(label(sub), label(va), network=net, trainer=trainer,
                             region_low=system.region.low, region_high=system.region.high,
                             out_dir=f"{args.out}/f{frac:g}", progress=False)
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
    out = REPO_ROOT / "experiments" / "ne39" / "classifier_scaling.json"
    out.write_text(json.dumps(rows, indent=2) + "\n")
    return rows


if __name__ == "__main__":
    main()
