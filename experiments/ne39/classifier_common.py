"""What the NE39 classifier studies share: the ``ne39`` data sets and how a classifier is scored.

Used by every study in this folder that reads those sets. The data sets are the ones stage
``ne39`` generated (named in ``paper_figures/metrics/ne39/generate.json``, stored in
``outputs/datasets/``). Results are written next to the scripts (:func:`write_result`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf
from scipy.stats import rankdata

from zubov_exp.paths import REPO_ROOT
from zubov_exp.solvers import zubov_values

DATA = REPO_ROOT / "outputs" / "datasets"
MODEL = REPO_ROOT / "models" / "ne39"
HERE = Path(__file__).parent


def load_sets(*splits: str) -> list[dict]:
    """The ``ne39`` stage's data sets, e.g. ``load_sets("train", "val")``."""
    gen = json.loads((REPO_ROOT / "paper_figures/metrics/ne39/generate.json").read_text())
    return [dict(np.load(DATA / gen[f"{s}_file"])) for s in splits]


def unstable_labels(ds: dict) -> np.ndarray:
    """1.0 where a data set's V is 1 (the classifier's target), else 0.0."""
    return (ds["V"] >= 1).astype(np.float64)


def label_verdicts(system, x: np.ndarray) -> np.ndarray:
    """Algorithm 1's verdict (1.0 = V = 1) at the rows of ``x``, with the M, alpha, delta_I and
    time cap that labelled the shipped model's data (``models/ne39/config.yaml``)."""
    made = OmegaConf.load(MODEL / "config.yaml")
    res = zubov_values(system, x, M=made.zubov.M, alpha=made.zubov.alpha, delta_I=made.zubov.delta_I,
                       t_max=made.solver.t_max, batch_size=5000, progress=True)
    return (res.V >= 1).astype(np.float64)


def write_result(name: str, out) -> None:
    """Print a study's result and write it as ``experiments/ne39/<name>``."""
    text = json.dumps(out, indent=2)
    print(text)
    (HERE / name).write_text(text + "\n")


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
