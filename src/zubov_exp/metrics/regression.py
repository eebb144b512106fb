"""Accuracy of ``V_NN`` against Algorithm 1's ``V``: pointwise error statistics (the paper
reports RMSE, 25th/75th percentiles and the maximum of ``V_NN - V``), stable/unstable
verdicts, and the RMSE on subsets of the data.
"""

from __future__ import annotations

import numpy as np

from zubov_exp.point_kinds import PointKind

#: the point kinds that :func:`split_rmse` splits by (those of a validation set)
SPLIT_KINDS = (PointKind.SAMPLE, PointKind.STABLE_TRAJ)


def _pair(pred, true, names=("pred", "true")) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(pred, dtype=np.float64)
    t = np.asarray(true, dtype=np.float64)
    if p.ndim != 1 or t.ndim != 1:
        raise ValueError(
            f"{names[0]} and {names[1]} must be 1-D arrays, got shapes {p.shape} and {t.shape}"
        )
    if p.shape != t.shape:
        raise ValueError(f"{names[0]} has shape {p.shape} but {names[1]} has shape {t.shape}")
    for name, a in zip(names, (p, t)):
        bad = ~np.isfinite(a)
        if bad.any():
            i = int(np.nonzero(bad)[0][0])
            raise ValueError(
                f"{name} must be finite; entry {i} is {a[i]} ({int(bad.sum())} in all)")
    return p, t


def _rmse(err: np.ndarray) -> float:
    return float(np.sqrt(np.mean(err * err))) if err.size else float("nan")


def error_stats(pred, true) -> dict:
    """Statistics of the pointwise error ``pred - true``.

    Parameters
    ----------
    pred, true : (N,) array_like
        ``V_NN(x)`` and ``V(x)`` on the same points.

    Returns
    -------
    dict
        ``rmse``, ``mean``, ``std``, ``p25``, ``median``, ``p75`` (percentiles of the
        signed error), ``max_abs`` (largest ``|error|``), ``n``. NaN entries for ``n = 0``.
    """
    p, t = _pair(pred, true)
    err = p - t
    if err.size == 0:
        nan = float("nan")
        return {"rmse": nan, "mean": nan, "std": nan, "p25": nan, "median": nan, "p75": nan,
                "max_abs": nan, "n": 0}
    p25, med, p75 = np.percentile(err, [25, 50, 75])
    return {
        "rmse": _rmse(err),
        "mean": float(err.mean()),
        "std": float(err.std()),
        "p25": float(p25),
        "median": float(med),
        "p75": float(p75),
        "max_abs": float(np.abs(err).max()),
        "n": int(err.size),
    }


def verdict_confusion(pred_V, true_V, level: float, in_region=None) -> dict:
    """Confusion counts of the verdict "inside the DOA" (stable = the positive class).

    A point is truly stable when ``true_V < 1`` (Algorithm 1 labels every point outside
    the DOA, or not settled within ``M``, with ``V = 1`` exactly) and predicted stable when
    ``pred_V < level`` and, given ``in_region``, the point lies in the model's region (the
    rule of ``ZubovModel.predict_doa``: a state outside it is called unstable).

    Parameters
    ----------
    pred_V, true_V : (N,) array_like
        ``V_NN(x)`` and ``V(x)``.
    level : float
        Threshold of the predicted verdict, in (0, 1] (see ``ZubovModel.predict_doa``).
    in_region : (N,) array_like of bool, optional
        ``model.in_region(x)``; then the result also holds ``n_outside_region``.

    Returns
    -------
    dict
        ``tp`` (stable, predicted stable), ``fp`` (unstable, predicted stable), ``fn``
        (stable, predicted unstable), ``tn``, ``n``, ``level`` (and ``n_outside_region``,
        the points outside the region, all predicted unstable, given ``in_region``); rates
        ``false_stable_rate = fp / (fp + tn)`` (share of the truly unstable points called
        stable, the dangerous error), ``false_unstable_rate = fn / (tp + fn)`` and
        ``accuracy``; a rate with an empty denominator is NaN.
    """
    if not (isinstance(level, (int, float)) and 0.0 < level <= 1.0):
        raise ValueError(f"level must lie in (0, 1], got {level!r}")
    p, t = _pair(pred_V, true_V, ("pred_V", "true_V"))
    stable, called = t < 1.0, p < level
    extra = {}
    if in_region is not None:
        inside = np.asarray(in_region)
        if inside.shape != p.shape or inside.dtype != bool:
            raise ValueError(f"in_region must be a bool array of shape {p.shape} like pred_V, "
                             f"got {inside.dtype} of shape {inside.shape}")
        called = called & inside
        extra = {"n_outside_region": int(np.sum(~inside))}
    tp = int(np.sum(stable & called))
    fp = int(np.sum(~stable & called))
    fn = int(np.sum(stable & ~called))
    tn = int(np.sum(~stable & ~called))

    def rate(a: int, b: int) -> float:
        return a / b if b else float("nan")

    return {
        "tp": tp, "fp": fp, "fn": fn, "tn": tn, "n": int(p.size), "level": float(level), **extra,
        "false_stable_rate": rate(fp, fp + tn),
        "false_unstable_rate": rate(fn, tp + fn),
        "accuracy": rate(tp + tn, p.size),
    }


def split_rmse(pred, true, kind, inner_level: float = 0.95) -> dict:
    """RMSE of ``pred - true`` on subsets of a data set.

    Parameters
    ----------
    pred, true : (N,) array_like
        ``V_NN(x)`` and ``V(x)``.
    kind : (N,) array_like of int
        :class:`~zubov_exp.point_kinds.PointKind`: ``SAMPLE`` (a uniform sample of the region)
        or ``STABLE_TRAJ`` (a point along a stable trajectory), as in a validation set.
    inner_level : float
        Splits the points into ``true < inner_level`` (inner) and the rest (outer, near or
        outside the DOA boundary).

    Returns
    -------
    dict
        ``rmse_all``, ``rmse_uniform``, ``rmse_trajectory``, ``rmse_inner``,
        ``rmse_outer`` and the matching counts ``n_*``; the RMSE of an empty subset is NaN.
    """
    p, t = _pair(pred, true)
    k = np.asarray(kind)
    if k.shape != p.shape:
        raise ValueError(f"kind must have shape {p.shape} like pred, got {np.shape(kind)}")
    bad = ~np.isin(k, SPLIT_KINDS)
    if bad.any():
        i = int(np.nonzero(bad)[0][0])
        raise ValueError(f"kind must be {' or '.join(f'{int(c)} ({c.name})' for c in SPLIT_KINDS)}; "
                         f"entry {i} is {k[i]}")
    err = p - t
    masks = {
        "all": np.ones(p.shape, dtype=bool),
        "uniform": k == PointKind.SAMPLE,
        "trajectory": k == PointKind.STABLE_TRAJ,
        "inner": t < inner_level,
        "outer": t >= inner_level,
    }
    out: dict = {}
    for name, m in masks.items():
        out[f"rmse_{name}"] = _rmse(err[m])
        out[f"n_{name}"] = int(m.sum())
    return out
