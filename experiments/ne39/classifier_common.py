"""What the NE39 classifier studies share: the ``ne39`` data sets and how a classifier is scored.

Used by ``classifier_scaling.py``, ``classifier_loss.py``, ``active_learning.py`` and
``label_check.py``. The data sets are the ones stage ``ne39`` generated (named in
``paper_figures/metrics/ne39/generate.json``, stored in ``outputs/datasets/``).
"""

from __future__ import annotations

import json

import numpy as np
from scipy.stats import rankdata

from zubov_exp.paths import REPO_ROOT

DATA = REPO_ROOT / "outputs" / "datasets"


def load_sets(*splits: str) -> list[dict]:
    """The ``ne39`` stage's data sets, e.g. ``load_sets("train", "val")``."""
    gen = json.loads((REPO_ROOT / "paper_figures/metrics/ne39/generate.json").read_text())
    return [dict(np.load(DATA / gen[f"{s}_file"])) for s in splits]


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


def operating_point(shipped, val: dict) -> tuple[np.ndarray, np.ndarray, dict]:
    """The validation set's uniform samples, their labels (True = V = 1) and the shipped
    composite model's scores there; every study compares at its false-unstable rate
    (``scores(...)["false_unstable_target"]``)."""
    samples = val["kind"] == 0
    xs, unstable = val["x"][samples], val["V"][samples] >= 1
    p = shipped.unstable_score(xs)
    return xs, unstable, scores(p, unstable, float(np.mean(p[~unstable] > shipped.theta)))
