"""Labels concentrated at the DOA boundary: bisection between stable and unstable samples.

For pairs ``(s, u)`` of a stable and an unstable state (each unstable sample paired with a
stable one close to it in the region-normalised metric), ``steps`` bisection steps on the
segment ``s + a (u - s)`` keep a stable end and an unstable end, so the last points lie within
``2^-steps |u - s|`` of the boundary on both sides. Every state evaluated on the way is a
labelled point (Algorithm 1's V), of kind ``PointKind.BOUNDARY``. The segment may cross the boundary more than once;
bisection then still ends at one crossing.
"""

from __future__ import annotations

import logging

import numpy as np

from zubov_exp.point_kinds import PointKind
from zubov_exp.solvers import zubov_values
from zubov_exp.systems.base import Box, System

log = logging.getLogger(__name__)


def pair_up(x_stable: np.ndarray, x_unstable: np.ndarray, box: Box, n_pairs: int,
            rng: np.random.Generator, candidates: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """``n_pairs`` (stable, unstable) pairs: a random unstable state and, of ``candidates``
    random stable states, the closest one in box-normalised coordinates."""
    scale = box.high - box.low
    u = x_unstable[rng.integers(0, len(x_unstable), n_pairs)]
    cand = rng.integers(0, len(x_stable), (n_pairs, candidates))
    d = (((x_stable[cand] - u[:, None, :]) / scale) ** 2).sum(-1)
    s = x_stable[cand[np.arange(n_pairs), d.argmin(1)]]
    return s, u


def bisect_boundary(system: System, s: np.ndarray, u: np.ndarray, steps: int,
                    progress=False, state_path=None, **solver_kw) -> dict:
    """Bisection on the segments ``s -> u``; returns every evaluated point with its V.

    With ``state_path`` the state after each step is saved there (atomically), and a rerun
    with the same segments continues after the last finished step.
    """
    import os
    from pathlib import Path

    a_lo, a_hi = np.zeros(len(s)), np.ones(len(s))
    xs, Vs = [], []
    if state_path is not None and Path(state_path).exists():
        st = np.load(state_path)
        if st["s"].shape == s.shape and np.array_equal(st["s"], s) and np.array_equal(st["u"], u):
            a_lo, a_hi = st["a_lo"], st["a_hi"]
            xs, Vs = list(st["xs"]), list(st["Vs"])
    for step in range(len(xs), steps):
        a = 0.5 * (a_lo + a_hi)
        x = s + a[:, None] * (u - s)
        res = _round(system, x, step, steps, progress, solver_kw)
        xs.append(x)
        Vs.append(res.V)
        a_lo = np.where(res.converged, a, a_lo)
        a_hi = np.where(res.converged, a_hi, a)
        if state_path is not None:
            tmp = f"{state_path}.{os.getpid()}.tmp.npz"
            np.savez(tmp, s=s, u=u, a_lo=a_lo, a_hi=a_hi, xs=np.stack(xs), Vs=np.stack(Vs))
            os.replace(tmp, state_path)
    x = np.concatenate(xs) if xs else np.zeros((0, system.dim))
    V = np.concatenate(Vs) if Vs else np.zeros(0)
    return {"x": x, "V": V, "kind": np.full(len(V), PointKind.BOUNDARY, np.int8),
            "width": np.linalg.norm(u - s, axis=1) * (a_hi - a_lo)}


def _round(system: System, x: np.ndarray, step: int, steps: int, progress, solver_kw: dict):
    """One bisection round; ``progress=True`` shows a bar that names the round."""
    if progress is not True:
        return zubov_values(system, x, progress=progress, **solver_kw)
    from tqdm.auto import tqdm

    with tqdm(total=len(x), unit="pt", desc=f"bisection round {step + 1}/{steps} [{system.name}]") as bar:
        return zubov_values(system, x, progress=bar.update, **solver_kw)


def add_boundary_points(system: System, data: dict, pairs: int, steps: int, box: Box, *,
                        seed: int, alpha: float, state_path=None, progress=False,
                        **solver_kw) -> dict:
    """``data`` with bisection points between its stable and unstable samples appended
    (``traj`` -1, ``t`` 0, ``status`` -1): ``pairs`` pairs matched in ``box``'s normalised
    metric (:func:`pair_up`, drawn from ``seed + 7919``), ``steps`` bisection steps each
    (:func:`bisect_boundary`, resumable through ``state_path``). ``data`` unchanged when its
    samples are all stable or all unstable."""
    sample = data["kind"] == PointKind.SAMPLE
    xs, V = data["x"][sample], data["V"][sample]
    if not (V < 1).any() or not (V >= 1).any():
        return data
    rng = np.random.default_rng(seed + 7919)
    s, u = pair_up(xs[V < 1], xs[V >= 1], box, pairs, rng)
    b = bisect_boundary(system, s, u, steps, alpha=alpha, progress=progress,
                        state_path=state_path, **solver_kw)
    n = len(b["V"])
    extra = {"x": b["x"], "V": b["V"], "kind": b["kind"], "traj": np.full(n, -1),
             "t": np.zeros(n), "status": np.full(n, -1, np.int8)}
    log.info("boundary: %d points from %d bisections of %d steps; final width median %.3g",
             n, pairs, steps, float(np.median(b["width"])))
    return {k: np.concatenate([data[k], extra[k]]) for k in data}
