"""When do the unstable samples that the classifiers miss lose synchronism?

``python experiments/ne39/miss_anatomy.py`` (needs the ensemble members of ``ensemble.py``;
about a minute) integrates the validation set's 475 unstable uniform samples for 60 s and
records, for each, the first time that some angle difference ``delta_i - delta_j`` has moved
more than pi from its equilibrium value (the first pole slip). It compares those times between
the samples that the 6-member ensemble mean calls unstable (p > 0.5), the ones it misses
(p <= 0.5) and the ones it misses with confidence (p < 0.05). Writes
``experiments/ne39/miss_anatomy.json``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from zubov_exp import load_model, load_system
from zubov_exp.solvers import zubov_values

sys.path.insert(0, str(Path(__file__).parent))
from classifier_common import MODEL, load_sets, operating_point, write_result  # noqa: E402
from ensemble import CACHE, CONFIDENT  # noqa: E402

T_END, N_T = 60.0, 1201


def first_slip(system, x0: np.ndarray) -> np.ndarray:
    """First recorded time at which an angle difference leaves its equilibrium value by > pi
    (inf: none within ``T_END``)."""
    te = np.linspace(0.0, T_END, N_T)
    res = zubov_values(system, x0, M=1e12, t_max=T_END, dT=T_END, t_eval=te, progress=True)
    d = res.x_eval[:, :, 1::2]  # (N, T, 10)
    d0 = system.delta0
    dev = (d[:, :, :, None] - d[:, :, None, :]) - (d0[:, None] - d0[None, :])
    slipped = np.nanmax(np.abs(dev), axis=(2, 3)) > np.pi
    return np.where(slipped.any(1), te[np.argmax(slipped, axis=1)], np.inf)


def summary(t: np.ndarray) -> dict:
    fin = t[np.isfinite(t)]
    return {"n": int(len(t)), "no_slip_within_60s": int(np.sum(~np.isfinite(t))),
            "median_s": float(np.median(fin)) if len(fin) else None,
            "quartiles_s": np.quantile(fin, [0.25, 0.75]).tolist() if len(fin) else None,
            "after_5s": int(np.sum(fin > 5.0))}


def main() -> dict:
    va, = load_sets("val")
    xs, unstable, _ = operating_point(load_model(MODEL), va)
    members = sorted(CACHE.glob("member_s*_e100.npz"))
    if len(members) < 2:
        raise SystemExit(f"run ensemble.py --train first: {len(members)} members in {CACHE}")
    p = np.mean([np.load(f)["val"] for f in members], axis=0)[unstable]
    t = first_slip(load_system("ne39"), xs[unstable])
    groups = {"caught (p > 0.5)": p > 0.5, "missed (p <= 0.5)": p <= 0.5,
              f"missed with confidence (p < {CONFIDENT})": p < CONFIDENT}
    out = {"members": len(members), **{k: summary(t[m]) for k, m in groups.items()}}
    write_result("miss_anatomy.json", out)
    return out


if __name__ == "__main__":
    main()
