"""Seeded initial states in a box: uniform, Sobol, and regular grids (for level curves).

:data:`SAMPLERS` is the one list of sampler kinds (``sampler.kind``, ``data.sampler`` and
``conf/sampler/`` name its keys).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from zubov_exp.checks import choices_text
from zubov_exp.systems.base import Box


def _uniform(n: int, dim: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).random((n, dim))


def _sobol(n: int, dim: int, seed: int) -> np.ndarray:
    from scipy.stats import qmc

    return qmc.Sobol(d=dim, scramble=True, seed=seed).random(n)


#: sampler kind -> ``(n, dim, seed) -> (n, dim)`` points in the unit cube
SAMPLERS: dict[str, Callable[[int, int, int], np.ndarray]] = {"uniform": _uniform, "sobol": _sobol}


def sample_box(box: Box, n: int, *, kind: str = "uniform", seed: int = 0) -> np.ndarray:
    """``n`` points in ``box`` as an ``(n, dim)`` float64 array; the same seed, the same points."""
    if n < 1:
        raise ValueError(f"number of samples must be >= 1, got {n}")
    if kind not in SAMPLERS:
        raise ValueError(f"unknown sampler kind {kind!r}; expected {choices_text(SAMPLERS)}")
    u = SAMPLERS[kind](n, box.dim, seed)
    return box.low + u * (box.high - box.low)


def grid_2d(box: Box, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An ``n x n`` grid over a 2-D box: ``(X1, X2, points)`` with points of shape (n*n, 2)."""
    if box.dim != 2:
        raise ValueError(f"grid_2d needs a 2-D box, got dim {box.dim}")
    g1 = np.linspace(box.low[0], box.high[0], n)
    g2 = np.linspace(box.low[1], box.high[1], n)
    X1, X2 = np.meshgrid(g1, g2)
    return X1, X2, np.column_stack([X1.ravel(), X2.ravel()])
