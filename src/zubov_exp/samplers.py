"""Seeded initial states in a box: uniform, Sobol, and regular grids (for level curves)."""

from __future__ import annotations

import numpy as np

from zubov_exp.systems.base import Box


def sample_box(box: Box, n: int, *, kind: str = "uniform", seed: int = 0) -> np.ndarray:
    """``n`` points in ``box`` as an ``(n, dim)`` float64 array; the same seed, the same points."""
    if n < 1:
        raise ValueError(f"number of samples must be >= 1, got {n}")
    if kind == "uniform":
        u = np.random.default_rng(seed).random((n, box.dim))
    elif kind == "sobol":
        from scipy.stats import qmc

        u = qmc.Sobol(d=box.dim, scramble=True, seed=seed).random(n)
    else:
        raise ValueError(f"unknown sampler kind {kind!r}; expected 'uniform' or 'sobol'")
    return box.low + u * (box.high - box.low)


def grid_2d(box: Box, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An ``n x n`` grid over a 2-D box: ``(X1, X2, points)`` with points of shape (n*n, 2)."""
    if box.dim != 2:
        raise ValueError(f"grid_2d needs a 2-D box, got dim {box.dim}")
    g1 = np.linspace(box.low[0], box.high[0], n)
    g2 = np.linspace(box.low[1], box.high[1], n)
    X1, X2 = np.meshgrid(g1, g2)
    return X1, X2, np.column_stack([X1.ravel(), X2.ravel()])
