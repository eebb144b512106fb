"""Batched embedded Runge--Kutta stepping in torch: one step for N independent samples.

Why hand-written: Algorithm 1 needs every sample to carry its own time, its own adaptive step
and its own stopping rule, with finished samples leaving the batch. ``torchdiffeq`` and
``torchode`` either share one step size across the batch or offer no per-sample events;
scipy integrates one sample at a time. This module is only the stepping (stages, error
estimate, step-size control); the Zubov stopping rules live in :mod:`zubov_exp.solvers.batched`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import torch

from zubov_exp.solvers.tableau import Tableau, error_norm

Rhs = Callable[[torch.Tensor], torch.Tensor]


@dataclass
class StepController:
    """Elementary step-size control, ``h_new = h * clip(safety * err^-1/(q+1), lo, hi)``."""

    safety: float = 0.9
    factor_min: float = 0.2
    factor_max: float = 5.0

    def factor(self, err: torch.Tensor, exponent: float) -> torch.Tensor:
        # err == 0 (exactly resolved step) gives the largest increase.
        f = self.safety * err.clamp_min(1e-300).pow(-exponent)
        return f.clamp_(self.factor_min, self.factor_max)


class BatchedRK:
    """Embedded explicit RK pair advancing a batch ``y`` of shape ``(N, n)`` with steps ``h`` (N,).

    Parameters
    ----------
    tableau : Tableau
    rhs : callable
        Autonomous right-hand side, ``(N, n) -> (N, n)``.
    rtol, atol : float
        Tolerances of the RMS error norm of Hairer, Norsett & Wanner (I, eq. 4.11).
    """

    def __init__(self, tableau: Tableau, rhs: Rhs, rtol: float, atol: float,
                 controller: StepController | None = None, rhs_out: bool = False):
        self.tab = tableau
        self.rhs = rhs
        self.rhs_out = rhs_out  # rhs(y, out=...) writes f(y) into the stage buffer itself
        self.rtol = float(rtol)
        self.atol = float(atol)
        self.controller = controller or StepController()
        self.exponent = 1.0 / (min(tableau.order, tableau.error_order) + 1)
        self._coef: dict[tuple, tuple] = {}

    def _coefficients(self, like: torch.Tensor):
        key = (like.device, like.dtype)
        if key not in self._coef:
            as_t = lambda v: torch.as_tensor(v, dtype=like.dtype, device=like.device)  # noqa: E731
            e3 = None if self.tab.e3 is None else as_t(self.tab.e3)
            self._coef[key] = (as_t(self.tab.a), as_t(self.tab.b), as_t(self.tab.e), e3)
        return self._coef[key]

    def initial_step(self, y: torch.Tensor, k1: torch.Tensor, h_max: torch.Tensor) -> torch.Tensor:
        """Starting step per sample (Hairer, Norsett & Wanner I, Sec. II.4, simplified)."""
        scale = self.atol + self.rtol * y.abs()
        d0 = (y / scale).pow(2).mean(-1).sqrt()
        d1 = (k1 / scale).pow(2).mean(-1).sqrt()
        h0 = torch.where((d0 < 1e-5) | (d1 < 1e-5), torch.full_like(d0, 1e-6), 0.01 * d0 / d1)
        y1 = y + h0[:, None] * k1
        d2 = ((self.rhs(y1) - k1) / scale).pow(2).mean(-1).sqrt() / h0
        dmax = torch.maximum(d1, d2)
        h1 = torch.where(dmax <= 1e-15, torch.maximum(torch.full_like(h0, 1e-6), h0 * 1e-3),
                         (0.01 / dmax.clamp_min(1e-300)).pow(1.0 / (self.tab.order + 1)))
        return torch.minimum(torch.minimum(100 * h0, h1), h_max)

    def step(self, y: torch.Tensor, h: torch.Tensor, k1: torch.Tensor):
        """One trial step.

        Returns ``(y_new, err, k_last)``: the propagated solution, the RMS error norm per
        sample (accept where ``err <= 1``) and ``f(y_new)`` (valid for FSAL tableaus; for
        others it is recomputed here).
        """
        a, b, e, e3 = self._coefficients(y)
        s = self.tab.stages
        N, n = y.shape
        K = torch.empty((s, N, n), dtype=y.dtype, device=y.device)
        K[0] = k1
        hc = h[:, None]
        flat = K.view(s, N * n)
        for i in range(1, s):
            incr = (a[i, :i] @ flat[:i]).view(N, n)
            if self.rhs_out:
                self.rhs(torch.addcmul(y, hc, incr), out=K[i])
            else:
                K[i] = self.rhs(torch.addcmul(y, hc, incr))
        y_new = torch.addcmul(y, hc, (b @ flat).view(N, n))
        err_vec = hc * (e @ flat).view(N, n)
        scale = torch.maximum(y.abs(), y_new.abs()).mul_(self.rtol).add_(self.atol)
        if e3 is None:
            err = (err_vec / scale).pow_(2).mean(-1).sqrt_()
        else:  # DOP853's two estimates (Tableau.e3, tableau.error_norm)
            err3 = ((hc * (e3 @ flat).view(N, n)) / scale).pow_(2).sum(-1)
            err = error_norm((err_vec / scale).pow_(2).sum(-1), err3, n)
        k_last = K[s - 1] if self.tab.fsal else self.rhs(y_new)
        return y_new, err, k_last
