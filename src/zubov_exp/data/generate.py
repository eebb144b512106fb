"""Algorithm 2, step 1: labelled data sets from Algorithm 1.

For every initial state ``x`` of ``S_0`` Algorithm 1 gives ``V(x)``; along each stable
trajectory the identity ``I(x(t)) = I(x) - z(t)`` labels further points exactly:

.. math::  V(x(t_k)) = \\tanh\\big(\\alpha\\,(I(x) - z(t_k))\\big)

(the paper's eq. ``eq_data_midpoint`` writes ``V(x) - z(t_k)``, an erratum; see NOTES.md).
The ``k`` times are chosen so that the labels spread over ``(0, V(x))``: stratified targets
``V(x) (j - u_j) / k``, ``u_j ~ U(0, 1)``, each matched to the nearest recorded point of the
trajectory. Optionally (``unstable_points``) points along unstable trajectories are added
with the label 1 -- the complement of the DOA is invariant, so the label is exact too.

Rows carry ``kind`` (:class:`~zubov_exp.point_kinds.PointKind`): a sample of ``S_0``, a point
on a stable trajectory, a point on an unstable trajectory.
"""

from __future__ import annotations

import numpy as np

from zubov_exp.data.shards import config_key, run_sharded
from zubov_exp.point_kinds import PointKind
from zubov_exp.samplers import sample_box
from zubov_exp.solvers import Status, zubov_values
from zubov_exp.systems.base import Box, System


def record_times(t_end: float, n: int) -> np.ndarray:
    """Recording grid ``[0, t_end]``, denser early where ``z`` grows fastest (sqrt spacing)."""
    return t_end * np.linspace(0.0, 1.0, n) ** 2


def label_trajectories(res, alpha: float, k: int, rng: np.random.Generator,
                       unstable_points: int = 0) -> dict:
    """Turn one Algorithm 1 result with ``x_eval``/``z_eval`` into labelled rows."""
    n, T, d = res.x_eval.shape
    xs, Vs, kinds, ids, ts = [], [], [], [], []
    conv = res.status == Status.CONVERGED
    for i in np.nonzero(conv)[0]:
        z = res.z_eval[i]
        ok = np.isfinite(z) & (res.t_eval > 0)
        if not ok.any() or k == 0:
            continue
        V_path = np.tanh(alpha * np.maximum(res.I[i] - z[ok], 0.0))
        targets = res.V[i] * (np.arange(1, k + 1) - rng.random(k)) / k
        cand = np.nonzero(ok)[0]
        picked = []
        for v in targets:
            order = np.argsort(np.abs(V_path - v))
            j = next((c for c in order if c not in picked), None)
            if j is not None:
                picked.append(j)
        for j in picked:
            xs.append(res.x_eval[i, cand[j]])
            Vs.append(V_path[j])
            kinds.append(PointKind.STABLE_TRAJ)
            ids.append(i)
            ts.append(res.t_eval[cand[j]])
    if unstable_points:
        for i in np.nonzero(~conv)[0]:
            ok = np.nonzero(np.isfinite(res.z_eval[i]) & (res.t_eval > 0))[0]
            for j in rng.choice(ok, size=min(unstable_points, ok.size), replace=False):
                xs.append(res.x_eval[i, j])
                Vs.append(1.0)
                kinds.append(PointKind.UNSTABLE_TRAJ)
                ids.append(i)
                ts.append(res.t_eval[j])
    return {
        "x": np.asarray(xs, dtype=np.float64).reshape(-1, d),
        "V": np.asarray(Vs, dtype=np.float64),
        "kind": np.asarray(kinds, dtype=np.int8),
        "traj": np.asarray(ids, dtype=np.int64),
        "t": np.asarray(ts, dtype=np.float64),
    }


def generate_rows(system: System, x0: np.ndarray, *, alpha: float, k: int, seed: int,
                  record_n: int = 241, record_t: float = 60.0, unstable_points: int = 0,
                  progress=False, **solver_kw) -> dict:
    """Algorithm 1 on ``x0`` plus trajectory points: one shard of a data set.

    ``seed`` drives the choice of trajectory points (so a shard is reproducible alone).
    ``traj`` indexes rows of ``x0``; sample rows have ``t = 0``.
    """
    te = record_times(record_t, record_n)
    res = zubov_values(system, x0, alpha=alpha, t_eval=te, progress=progress, **solver_kw)
    extra = label_trajectories(res, res.params.alpha_value, k, np.random.default_rng(seed),
                               unstable_points=unstable_points)
    n = len(x0)
    return {
        "x": np.concatenate([x0, extra["x"]]),
        "V": np.concatenate([res.V, extra["V"]]),
        "kind": np.concatenate([np.full(n, PointKind.SAMPLE, np.int8), extra["kind"]]),
        "traj": np.concatenate([np.arange(n), extra["traj"]]),
        "t": np.concatenate([np.zeros(n), extra["t"]]),
        "status": np.concatenate([res.status, np.full(len(extra["V"]), -1, np.int8)]),
        "wall_time": np.full(n + len(extra["V"]), res.wall_time / max(n, 1)),
    }


def build_dataset(system: System, box: Box, *, n_traj: int, seed: int, folder, alpha: float | None,
                  k: int = 4, sampler: str = "uniform", shard_size: int = 1000,
                  record_n: int = 241, record_t: float = 60.0, unstable_points: int = 0,
                  progress: bool = False, desc: str | None = None, executor=None,
                  **solver_kw) -> dict:
    """A whole data set (``S_0`` of ``n_traj`` states plus trajectory points), resumable.

    Shards are written under ``folder``; an interrupted build, rerun with the same arguments,
    computes only the missing shards and returns exactly what an uninterrupted build returns
    (each shard's trajectory-point choice is seeded by ``seed`` and its first row).
    ``traj`` in the result indexes ``S_0`` (0 .. n_traj-1). ``desc`` labels the progress bar.
    ``executor`` runs the shards (:mod:`zubov_exp.executors`); it is not part of the key, as
    the result does not depend on it.
    """
    x0 = sample_box(box, n_traj, kind=sampler, seed=seed)
    opts = dict(alpha=alpha, k=k, record_n=record_n, record_t=record_t,
                unstable_points=unstable_points, **solver_kw)
    key = config_key(system.describe(), opts, sampler, seed, n_traj)
    return label_states(system, x0, key=key, seed=seed, folder=folder, shard_size=shard_size,
                        progress=progress, desc=desc or f"data [{system.name}, seed {seed}]",
                        executor=executor, **opts)


def label_states(system: System, x0: np.ndarray, *, key: str, seed: int, folder,
                 shard_size: int = 1000, progress: bool = False, desc: str | None = None,
                 executor=None, **opts) -> dict:
    """:func:`generate_rows` on given states ``x0`` (``S_0``), in resumable shards under
    ``folder``; ``key`` must change whenever ``x0`` or the options ``opts`` of
    :func:`generate_rows` do (a rerun with another key starts over)."""

    def compute(rows, update, start):
        shard_seed = int(config_key(seed, start)[:8], 16)
        out = generate_rows(system, rows, seed=shard_seed, progress=update or False, **opts)
        out["traj"] = out["traj"] + start
        return out

    return run_sharded(x0, compute, folder, key, shard_size=shard_size, progress=progress,
                       desc=desc or f"data [{system.name}, seed {seed}]", executor=executor)
