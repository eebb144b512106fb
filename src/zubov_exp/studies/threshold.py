"""How the classifier threshold of a classifier + regressor model trades RMSE against safety.

``python -m zubov_exp.studies.threshold [--model DIR] [--split val]`` (stage
``study_threshold``, seconds) loads the composite model (default ``models/ne39``) and the
split's data set of stage ``ne39``, and writes, for a range of thresholds theta, the RMSE of
V_NN, the false-stable rate (true V = 1 called V_NN < 0.99), the false-unstable rate and the
largest error, with the regressor alone beside them, to
``paper_figures/metrics/studies/threshold.json``.
"""

from __future__ import annotations

import numpy as np

from zubov_exp.models import load_model
from zubov_exp.studies.common import load_sets, parser, write_result

THETAS = (0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002)


def main(argv: list[str] | None = None) -> dict:
    ap = parser(__doc__)
    ap.add_argument("--split", default="val")
    ap.add_argument("--level", type=float, default=0.99)
    args = ap.parse_args(argv)
    model = load_model(args.model)
    data, = load_sets(args, args.split)
    x, V = data["x"], data["V"]
    p = model.unstable_score(x)
    r = np.clip(model.regressor(x), 0, 1)
    uns = V >= 1
    calibrated = model.info.get("calibrated_theta")
    grid = set(THETAS) | {model.theta} | ({calibrated} if calibrated is not None else set())
    rows = []
    for th in sorted(grid, reverse=True):
        pred = np.where(p > th, 1.0, r)
        e = pred - V
        rows.append({"theta": th, "rmse": float(np.sqrt(np.mean(e ** 2))),
                     "false_stable": float(np.mean(pred[uns] < args.level)),
                     "false_unstable": float(np.mean(p[~uns] > th)), "max_abs": float(np.abs(e).max()),
                     "shipped": th == model.theta, "calibrated": th == calibrated})
    out = {"split": args.split, "n_points": int(len(V)), "n_V_equal_1": int(uns.sum()),
           "level": args.level, "model_theta": model.theta, "calibrated_theta": calibrated,
           "regressor_rmse": float(np.sqrt(np.mean((r - V) ** 2))),
           "regressor_rmse_stable": float(np.sqrt(np.mean((r - V)[~uns] ** 2))), "rows": rows}
    write_result(args, "threshold", out)
    return out


if __name__ == "__main__":
    main()
