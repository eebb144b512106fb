"""Compiled (numba) fault-on integration of the swing equations, many cases per Python call.

Why not ``scipy.integrate.solve_ivp``: for a 20-state system its cost is Python overhead, not
arithmetic (issue 12's profile: a right-hand side of ~50 us and a step loop in Python, some
170 evaluations per fault-on run; a ``V_NN`` CCT search spent 45 % of its time there). Why
not Algorithm 1's batched integrator (:mod:`zubov_exp.solvers.rk`, torch): it is made for
thousands of states of one system, and for ten 20-state cases its ~60 small torch operations
per step cost more than scipy's loop. And why not a compiled ODE library: those on the
registries here (numbalsoda 0.3, 2022; numbakit-ode 0.5, 2022) are unmaintained, take no
per-case coupling matrices and give no dense output. So this module writes the small part that matters by hand:

* :func:`swing_rhs_one` -- :func:`zubov_exp.systems.ne39.swing_rhs` for one state, the same
  formula term by term (tests/test_fault_on.py holds them equal to round-off); it lives in
  :mod:`zubov_exp.systems.swing_numba`, where Algorithm 1's compiled kernel reuses it;
* :func:`dopri5_many` -- the Dormand--Prince 5(4) pair of
  :mod:`zubov_exp.solvers.tableau` (its coefficients passed in, not copied), elementary step
  control with :class:`zubov_exp.solvers.rk.StepController`'s constants and scipy's error
  norm, steps capped at ``h_max``, several cases in one call; it records every accepted
  step's ``(t, y, f)`` and its dense-output term;
* :func:`dense_eval` -- the pair's 4th-order continuous extension (Hairer, Norsett &
  Wanner, *Solving ODEs I*, II.6; ``Tableau.dense``): cubic Hermite between a step's ends
  plus one quartic term per step.

The first call in a checkout compiles; ``cache=True`` keeps the machine code in
``__pycache__``, so a later process loads it (benchmarks/README.md has the seconds of each).
:func:`dopri5_many` is the step loop; one trial step (:func:`_trial_step`), its dense-output
term (:func:`_dense_term`) and the pole-slip test (:func:`_slipped`) are compiled functions of
their own, which numba inlines.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from zubov_exp.systems.swing_numba import SCRATCH_PER_STATE, swing_rhs_one  # noqa: F401 - re-exported


@njit(cache=True, fastmath=False)
def dopri5_many(Y0, T0, t1, H, E, Pm, c, Dn, Ks, rtol, atol, h_max, A, B, ERR, DENSE,
                safety, fmin, fmax, cap, w_coi, ref, slip):  # pragma: no cover - compiled
    """Integrate case ``i`` (network ``Ks[i]``) from ``(T0[i], Y0[i])`` towards ``t1`` with
    first trial step ``H[i]``, recording at most ``cap`` accepted steps per case; one call
    for all cases (a call from Python costs about as much as a few steps).

    Returns ``(TS, YS, FS, RS, N, H_next)``: for case ``i`` the first ``N[i] + 1`` rows of
    ``TS[i], YS[i], FS[i]`` are the knots ``(t, y, f(y))``, row 0 the start, ``RS[i, k]``
    the quartic term of step ``k -> k + 1``'s dense output (``h sum_j DENSE_j k_j``; 0 in the
    last row); the case reached ``t1`` when ``TS[i, N[i]] == t1`` (else call again from row
    ``N[i]``). ``H_next[i]`` is the step the controller proposes next. Raises if a step
    underflows.

    A case also stops at the first accepted step after which an angle measured from the
    centre of angle (weights ``w_coi``, summing to 1) lies more than ``slip`` rad from its
    reference ``ref`` (``slip = inf``: never); ``SLIPPED[i]`` says it did (the seventh
    output).
    """
    n_cases, d = Y0.shape
    s = B.size
    TS = np.empty((n_cases, cap + 1))
    YS = np.empty((n_cases, cap + 1, d))
    FS = np.empty((n_cases, cap + 1, d))
    RS = np.empty((n_cases, cap + 1, d))
    N = np.zeros(n_cases, dtype=np.int64)
    H_next = np.empty(n_cases)
    SLIPPED = np.zeros(n_cases, dtype=np.bool_)
    k = np.empty((s, d))
    yi = np.empty(d)
    cs = np.empty(SCRATCH_PER_STATE * d)
    for ic in range(n_cases):
        K = Ks[ic]
        ts, ys, fs, rs = TS[ic], YS[ic], FS[ic], RS[ic]
        ts[0] = T0[ic]
        ys[0] = Y0[ic]
        swing_rhs_one(ys[0], E, Pm, c, Dn, K, fs[0], cs)
        t = T0[ic]
        n = 0
        h = min(H[ic], h_max)
        while n < cap and t < t1:
            rem = t1 - t
            last = h >= rem * (1.0 - 1e-9)  # no sliver of a step left before t1
            h_try = rem if last else h
            if not last and h_try <= 1e-14 * max(1.0, abs(t)):
                raise RuntimeError("fault-on integration: step size underflow")
            err = _trial_step(ys[n], fs[n], h_try, E, Pm, c, Dn, K, rtol, atol, A, ERR, k, yi,
                              cs)
            if err <= 1.0:
                _dense_term(k, h_try, DENSE, rs[n])
                fac = fmax if err == 0.0 else min(fmax, max(fmin, safety * err ** -0.2))
                t = t1 if last else t + h_try
                n += 1
                ts[n] = t
                ys[n] = yi
                fs[n] = k[s - 1]
                h = min(h_max, h_try * fac) if not last else min(h_max, max(h, h_try * fac))
                if slip < np.inf and _slipped(yi, w_coi, ref, slip):
                    SLIPPED[ic] = True
                    break
            else:
                h = h_try * max(fmin, safety * err ** -0.2)
        rs[n] = 0.0
        N[ic] = n
        H_next[ic] = h
    return TS, YS, FS, RS, N, H_next, SLIPPED


@njit(cache=True, fastmath=False)
def _trial_step(y, f, h, E, Pm, c, Dn, K, rtol, atol, A, ERR, k, yi, cs):  # pragma: no cover
    """One Dormand--Prince trial step of size ``h`` from ``(y, f(y))``: the stages into ``k``
    (FSAL: the last stage is at the new state, A's last row being B, so ``yi`` ends as
    ``y_new`` and ``k[-1]`` as ``f(y_new)``); returns scipy's RMS error norm of the
    embedded estimate (accept when <= 1)."""
    s, d = k.shape
    k[0] = f
    for i in range(1, s):
        for j in range(d):
            acc = 0.0
            for q in range(i):
                acc += A[i, q] * k[q, j]
            yi[j] = y[j] + h * acc
        swing_rhs_one(yi, E, Pm, c, Dn, K, k[i], cs)
    err = 0.0
    for j in range(d):
        e = 0.0
        for q in range(s):
            e += ERR[q] * k[q, j]
        sc = atol + rtol * max(abs(y[j]), abs(yi[j]))
        r = h * e / sc
        err += r * r
    return np.sqrt(err / d)


@njit(cache=True, fastmath=False)
def _dense_term(k, h, DENSE, out):  # pragma: no cover - compiled
    """An accepted step's quartic dense-output term ``h sum_q DENSE_q k_q`` into ``out``."""
    s, d = k.shape
    for j in range(d):
        e = 0.0
        for q in range(s):
            e += DENSE[q] * k[q, j]
        out[j] = h * e


@njit(cache=True, fastmath=False)
def _slipped(y, w_coi, ref, slip):  # pragma: no cover - compiled
    """Whether an angle of ``y`` measured from the centre of angle (weights ``w_coi``) lies
    more than ``slip`` rad from its reference ``ref``."""
    m = ref.size
    coi = 0.0
    for i in range(m):
        coi += w_coi[i] * y[2 * i + 1]
    for i in range(m):
        if abs(y[2 * i + 1] - coi - ref[i]) > slip:
            return True
    return False


@njit(cache=True, fastmath=False)
def dense_eval(TS, YS, FS, RS, starts, stops, case, t, out):  # pragma: no cover - compiled
    """``out[r] = y(t[r])`` of case ``case[r]`` by the pair's dense output on its knots: rows
    ``starts[i]:stops[i]`` of ``TS, YS, FS, RS`` (:func:`dopri5_many`'s, increasing times,
    ``t[r]`` inside them; a single knot is the state itself): the cubic Hermite interpolant
    of ``(y, f)`` at a step's ends plus ``u^2 (1 - u)^2 RS[k]``."""
    d = YS.shape[1]
    for r in range(t.size):
        lo, hi = starts[case[r]], stops[case[r]]
        tr = t[r]
        if hi - lo == 1:
            for j in range(d):
                out[r, j] = YS[lo, j]
            continue
        k = lo + np.searchsorted(TS[lo:hi], tr, side="right") - 1
        if k >= hi - 1:
            k = hi - 2
        if k < lo:
            k = lo
        h = TS[k + 1] - TS[k]
        u = (tr - TS[k]) / h
        h00 = (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u)
        h10 = u * (1.0 - u) * (1.0 - u) * h
        h01 = u * u * (3.0 - 2.0 * u)
        h11 = u * u * (u - 1.0) * h
        q = u * u * (1.0 - u) * (1.0 - u)
        for j in range(d):
            out[r, j] = (h00 * YS[k, j] + h10 * FS[k, j] + h01 * YS[k + 1, j]
                         + h11 * FS[k + 1, j] + q * RS[k, j])
