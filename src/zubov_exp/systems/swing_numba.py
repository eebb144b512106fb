"""The swing equations of one state in numba: the fault-on march's right-hand side
(:mod:`zubov_exp.transient.swing_kernel`) and the hook of swing systems for Algorithm 1's
compiled kernel (:meth:`zubov_exp.systems.base.System.numba_rhs`).

It lives in the systems layer so that a system can hand it to the solvers without importing
the transient room (which builds on the solvers). It reads only the arrays a swing system
already exposes: ``params_for(numpy)`` (``E, Pm, c, Dn, K``, see
:func:`zubov_exp.systems.ne39.swing_params`), ``stability`` and, for ``no_slip``,
``_stability_arrays(numpy)`` (``JT, xe, A, b``); any number of machines.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from zubov_exp.systems.base import NumbaRhs

#: :data:`zubov_exp.systems.ne39.OMEGA0` (repeated so that this module need not import
#: ne39, which imports it; tests/test_kernel.py holds them equal).
OMEGA0 = 120.0 * np.pi


@njit(cache=True, fastmath=False)
def swing_rhs_one(y, E, Pm, c, Dn, K, out, cs):  # pragma: no cover - compiled
    """``out = f(y)`` for one interleaved ``(2m,)`` state; ``K`` is ``(2m, 2m)``
    (:func:`zubov_exp.systems.ne39._coupling`), ``cs`` a ``(2m,)`` scratch array (an
    allocation per call would cost as much as the arithmetic)."""
    m = E.size
    for i in range(m):
        d = y[2 * i + 1]
        cs[i] = np.cos(d)
        cs[m + i] = np.sin(d)
    for i in range(m):
        u = 0.0
        v = 0.0
        for k in range(m):
            ce = cs[k] * E[k]
            se = cs[m + k] * E[k]
            u += ce * K[k, i] + se * K[m + k, i]
            v += ce * K[k, m + i] + se * K[m + k, m + i]
        pe = E[i] * (cs[m + i] * u + cs[i] * v)
        dw = y[2 * i] - OMEGA0
        out[2 * i] = c[i] * (Pm[i] - Dn[i] * dw - pe)
        out[2 * i + 1] = dw


@njit(cache=True, fastmath=False)
def swing_resync(y, p, out, work):  # pragma: no cover - compiled
    """``f`` and the ``resync`` weight ``W = f^T f / 1000``; ``p = (E, Pm, c, Dn, K)``."""
    E, Pm, c, Dn, K = p[0], p[1], p[2], p[3], p[4]
    swing_rhs_one(y, E, Pm, c, Dn, K, out, work)
    n = 2 * E.size
    s = 0.0
    for j in range(n):
        s += out[j] * out[j]
    out[n] = s / 1000.0


@njit(cache=True, fastmath=False)
def swing_no_slip(y, p, out, work):  # pragma: no cover - compiled
    """``f`` and the ``no_slip`` weight ``W = |J (x - x_e)|^2 / 1000``;
    ``p = (E, Pm, c, Dn, K, JT, xe, A, b)``."""
    E, Pm, c, Dn, K, JT, xe = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    swing_rhs_one(y, E, Pm, c, Dn, K, out, work)
    n = 2 * E.size
    s = 0.0
    for j in range(n):
        acc = 0.0
        for q in range(n):
            acc += (y[q] - xe[q]) * JT[q, j]
        s += acc * acc
    out[n] = s / 1000.0


@njit(cache=True, fastmath=False)
def swing_pole_slip(y, p):  # pragma: no cover - compiled
    """The ``no_slip`` pole-slip test ``max |x A - b| > 2 pi`` of one state."""
    A, b = p[7], p[8]
    n, m = A.shape
    for j in range(m):
        acc = 0.0
        for q in range(n):
            acc += y[q] * A[q, j]
        if abs(acc - b[j]) > 2.0 * np.pi:
            return True
    return False


def swing_hook(system) -> NumbaRhs:
    """:class:`NumbaRhs` of a swing system (NE39 and its post-fault variants)."""
    like = np.empty((0, system.dim))
    p = system.params_for(like)
    base = tuple(np.ascontiguousarray(p[k], dtype=np.float64) for k in ("E", "Pm", "c", "Dn", "K"))
    if system.stability == "resync":
        return NumbaRhs(fn=swing_resync, params=base, work=system.dim)
    a = system._stability_arrays(like)
    extra = tuple(np.ascontiguousarray(a[k], dtype=np.float64) for k in ("JT", "xe", "A", "b"))
    return NumbaRhs(fn=swing_no_slip, params=base + extra, event=swing_pole_slip, work=system.dim)
