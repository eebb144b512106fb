"""Reversed van der Pol oscillator (Kang, Sun & Xu, Example 1).

.. math::

    \\dot x_1 = -x_2, \\qquad \\dot x_2 = x_1 - \\mu (1 - x_1^2) x_2

with :math:`\\mu = 1` in the paper. The origin is asymptotically stable; its domain of
attraction is bounded by the unstable limit cycle of this system, which is the stable limit
cycle of the ordinary (forward-time) van der Pol oscillator. ``W(x) = |x|^2``.

The paper does not state its sampling box; the limit cycle reaches ``|x1| ~ 2.01`` and
``|x2| ~ 2.68``, so the default region ``[-3, 3]^2`` holds the whole DOA with margin.
"""

from __future__ import annotations

import numpy as np

from zubov_exp.checks import require_positive
from zubov_exp.systems.base import Box, NumbaRhs, System, xp_of


class ReversedVanDerPol(System):
    name = "vdp"
    source = "Kang, Sun & Xu, Example 1 (analytic model, no data)"

    def __init__(self, mu: float = 1.0, box: float = 3.0):
        require_positive("vdp: mu", mu)
        if not np.isfinite(box) or box <= 0:
            raise ValueError(f"vdp: box (half-width of the region) must be > 0, got {box}")
        self.mu = float(mu)
        super().__init__(["x1", "x2"], np.zeros(2), Box(np.full(2, -box), np.full(2, box)))

    def f(self, x):
        xp = xp_of(x)
        x1, x2 = x[..., 0], x[..., 1]
        return xp.stack([-x2, x1 - self.mu * (1.0 - x1 * x1) * x2], -1)

    def W(self, x):
        # |x|^2 written out: a reduction over a length-2 axis costs more than two products
        x1, x2 = x[..., 0], x[..., 1]
        return x1 * x1 + x2 * x2

    def numba_rhs(self) -> NumbaRhs:
        """``f`` and ``W`` of one state for the compiled Algorithm 1 kernel (``params = (mu,)``)."""
        return NumbaRhs(fn=_vdp_rhs_one(), params=(self.mu,))

    def limit_cycle(self, n_points: int = 2000, rtol: float = 1e-12) -> np.ndarray:
        """The DOA boundary, computed independently of Algorithm 1.

        Integrates the *forward* van der Pol oscillator (time-reversed vector field) with
        scipy's DOP853 until transients die out, then returns one period sampled at
        ``n_points`` points as an ``(n_points, 2)`` array (closed curve, last != first).
        """
        from scipy.integrate import solve_ivp

        def fwd(_t, y):
            return -self.f(y[None, :])[0]

        warm = solve_ivp(fwd, (0.0, 100.0), [2.0, 0.0], method="DOP853", rtol=rtol, atol=rtol)
        y0 = warm.y[:, -1]

        # Period: successive upward crossings of x2 = 0 with x1 > 0 (forward time).
        def crossing(_t, y):
            return y[1]

        crossing.direction = 1.0
        per = solve_ivp(fwd, (0.0, 50.0), y0, method="DOP853", rtol=rtol, atol=rtol,
                        events=crossing, dense_output=True)
        t_ev = per.t_events[0]
        t_ev = t_ev[t_ev > 1e-6]
        period = t_ev[1] - t_ev[0]
        ts = t_ev[0] + np.linspace(0.0, period, n_points, endpoint=False)
        return per.sol(ts).T


def _vdp_rhs_one():
    """The njit ``rhs(y, params, out, work)`` of :class:`ReversedVanDerPol` (compiled on first
    use, cached on disk; numba is imported only here so that loading the system stays light)."""
    global _VDP_RHS
    if _VDP_RHS is None:
        from numba import njit

        @njit(cache=True)
        def vdp_rhs_one(y, params, out, work):  # pragma: no cover - compiled
            x1 = y[0]
            x2 = y[1]
            out[0] = -x2
            out[1] = x1 - params[0] * (1.0 - x1 * x1) * x2
            out[2] = x1 * x1 + x2 * x2

        _VDP_RHS = vdp_rhs_one
    return _VDP_RHS


_VDP_RHS = None
