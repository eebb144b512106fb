"""How the classifier threshold of a classifier + regressor model trades RMSE against safety.

``python experiments/ne39/threshold_study.py [MODEL] [--split val]`` loads a composite model
(default ``models/ne39``) and the split's data set (from ``paper_figures/metrics/ne39/
generate.json``), and prints, for a range of thresholds theta, the RMSE of V_NN, the
false-stable rate (true V = 1 called V_NN < 0.99) and the false-unstable rate.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from zubov_exp.models import load_model
from zubov_exp.paths import REPO_ROOT


def main() -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model", nargs="?", default=str(REPO_ROOT / "models" / "ne39"))
    ap.add_argument("--split", default="val")
    ap.add_argument("--metrics", default=str(REPO_ROOT / "paper_figures/metrics/ne39/generate.json"))
    ap.add_argument("--level", type=float, default=0.99)
    args = ap.parse_args()
    model = load_model(args.model)
    gen = json.loads(open(args.metrics).read())
    data = dict(np.load(REPO_ROOT / "outputs" / "datasets" / gen[f"{args.split}_file"]))
    x, V = data["x"], data["V"]
    p = model.unstable_score(x)
    r = np.clip(model.regressor(x), 0, 1)
    uns = V >= 1
    rows = []
    print(f"{args.split}: {len(V)} points, {uns.sum()} with V = 1; regressor alone: RMSE "
          f"{np.sqrt(np.mean((r - V) ** 2)):.4f}, on V < 1: {np.sqrt(np.mean((r - V)[~uns] ** 2)):.4f}")
    print("theta      RMSE    false-stable  false-unstable  max|err|")
    calibrated = model.info.get("calibrated_theta")
    grid = {model.theta, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002}
    if calibrated is not None:
        grid.add(calibrated)
    for th in sorted(grid, reverse=True):
        pred = np.where(p > th, 1.0, r)
        e = pred - V
        row = {"theta": th, "rmse": float(np.sqrt(np.mean(e ** 2))),
               "false_stable": float(np.mean(pred[uns] < args.level)),
               "false_unstable": float(np.mean(p[~uns] > th)), "max_abs": float(np.abs(e).max())}
        rows.append(row)
        mark = ("  <- the model's theta" if th == model.theta else "") + (
            "  <- calibrated (false-stable target on the calibration set)" if th == calibrated else "")
        print(f"{th:<9.4g} {row['rmse']:.4f}  {row['false_stable']:12.4f}  {row['false_unstable']:14.4f}"
              f"  {row['max_abs']:.3f}{mark}")
    return rows


if __name__ == "__main__":
    main()
