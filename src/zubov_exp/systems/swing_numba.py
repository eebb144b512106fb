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


#: scratch values per state component that :func:`swing_rhs_one` needs (``2 * 2m``)
SCRATCH_PER_STATE = 2

#: from this many machines on, :func:`swing_rhs_one` runs the coupling sums column-wise
#: (vectorised); below it, one dependent chain per machine is faster (NE39's 10)
COLUMNWISE_FROM = 16


@njit(cache=True, fastmath=False)
def swing_rhs_one(y, E, Pm, c, Dn, K, out, cs):  # pragma: no cover - compiled
    """``out = f(y)`` for one interleaved ``(2m,)`` state; ``K`` is ``(2m, 2m)``
    (:func:`zubov_exp.systems.ne39._coupling`), ``cs`` a scratch array of
    ``SCRATCH_PER_STATE * 2m`` values (an allocation per call would cost as much as the
    arithmetic).

    ``P_e,i = E_i (sin d_i u_i + cos d_i v_i)`` with ``u_i = sum_k (E_k cos d_k K[k, i] +
    E_k sin d_k K[m + k, i])`` and ``v_i`` the same over the columns ``m + i``. With
    ``COLUMNWISE_FROM`` machines or more, the sums run with ``k`` outside and the machines
    inside, accumulating ``(u_i, v_i)`` in ``out[2i], out[2i + 1]`` (which then receive
    ``f``): independent components the compiler vectorises, instead of two dependent chains
    of ``2m`` additions per machine. Each sum still adds its terms in the order ``k = 0, 1,
    ...``, so both forms give the same bits. Measured per right-hand side on one thread
    (``benchmarks/swing_rhs.py``): WECC's 29 machines 2.38 -> 1.44 us; NE39's 10 machines
    are faster by chains (0.33 against 0.55 us column-wise, a one-off comparison), hence
    the switch."""
    m = E.size
    for i in range(m):
        d = y[2 * i + 1]
        cs[i] = np.cos(d)
        cs[m + i] = np.sin(d)
    columnwise = m >= COLUMNWISE_FROM
    if columnwise:
        for i in range(m):
            cs[2 * m + i] = cs[i] * E[i]
            cs[3 * m + i] = cs[m + i] * E[i]
        for i in range(2 * m):
            out[i] = 0.0
        for k in range(m):
            a = cs[2 * m + k]
            b = cs[3 * m + k]
            for i in range(m):
                out[2 * i] += a * K[k, i] + b * K[m + k, i]
                out[2 * i + 1] += a * K[k, m + i] + b * K[m + k, m + i]
    for i in range(m):
        if columnwise:
            u = out[2 * i]
            v = out[2 * i + 1]
        else:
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
    # J (x - x_e) into work[:n] (free again after swing_rhs_one), q outside and the
    # components inside as in swing_rhs_one's column-wise sums (each component's terms in
    # the order q = 0, 1, ...: the same bits as one chain per component, vectorised)
    for j in range(n):
        work[j] = 0.0
    for q in range(n):
        dq = y[q] - xe[q]
        for j in range(n):
            work[j] += dq * JT[q, j]
    s = 0.0
    for j in range(n):
        s += work[j] * work[j]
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
        return NumbaRhs(fn=swing_resync, params=base, work=SCRATCH_PER_STATE * system.dim)
    a = system._stability_arrays(like)
    extra = tuple(np.ascontiguousarray(a[k], dtype=np.float64) for k in ("JT", "xe", "A", "b"))
    return NumbaRhs(fn=swing_no_slip, params=base + extra, event=swing_pole_slip,
                     work=SCRATCH_PER_STATE * system.dim)
