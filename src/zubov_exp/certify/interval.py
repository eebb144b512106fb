"""Interval arithmetic in float64 with outward rounding, vectorised over many boxes.

An interval array is a pair ``(lo, hi)`` of float64 arrays of the same shape. Every operation
rounds its result outward: the true result of the exact real operation on any points of the
operand intervals lies in ``[lo, hi]``.

- Elementwise ``+``, ``-``, ``*`` round each bound once in round-to-nearest, so one ulp
  outward (:func:`down`, :func:`up`) covers the error (IEEE 754 basic operations are correctly rounded).
- A matrix product with a point matrix ``W`` (``(n, k) @ (k, ...)``) is done in midpoint-radius
  form; the summation error of a length-``k`` dot product is bounded a priori by
  ``gamma_{k+2} * (|W| |m| + |W| r)`` (Higham, *Accuracy and Stability*, eq. 3.5), added
  outward.
- ``tanh``, ``sin`` and ``cos`` are not taken from libm (not correctly rounded): their
  enclosures at float64 points (:func:`tanh_point`, :func:`sin_cos_point`) use the basic
  operations only, with a priori error bounds, so the enclosures of a tanh network and of a
  field built from ``+ - * /``, powers, ``sqrt``, ``sin``, ``cos`` rest on IEEE 754 alone.
  The other elementary functions (exp, log, ...) are libm's widened by :data:`LIBM_REL`; the
  boxes that close an interval-form proof are also re-checked with Arb (python-flint) in
  :mod:`zubov_exp.certify.recheck`.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

U = 2.0 ** -53  # unit round-off of float64
TINY = 2.0 ** -1000  # covers underflow in a product sum (far below any bound that matters)
TANH_REL = 2.0 ** -48  # >= 8 ulp of the result: covers libm's tanh (glibc: <= 2 ulp)

Interval = tuple[np.ndarray, np.ndarray]


def down(a: np.ndarray) -> np.ndarray:
    """A float64 at most ``a``'s next float below: ``a - (2^-51 |a| + TINY)``.

    ``2^-51 |a|`` (rounded) is at least one ulp of ``a``, so the exact difference lies at or
    below the next float down, and round-to-nearest cannot bring it back above ``a``. Much
    cheaper than ``np.nextafter`` on large arrays.
    """
    return a - (np.abs(a) * 2.0 ** -51 + TINY)


def up(a: np.ndarray) -> np.ndarray:
    """A float64 at least ``a``'s next float above (see :func:`down`)."""
    return a + (np.abs(a) * 2.0 ** -51 + TINY)


def point(a) -> Interval:
    a = np.asarray(a, dtype=np.float64)
    return a, a.copy()


def add(a: Interval, b: Interval) -> Interval:
    return down(a[0] + b[0]), up(a[1] + b[1])


def sub(a: Interval, b: Interval) -> Interval:
    return down(a[0] - b[1]), up(a[1] - b[0])


def neg(a: Interval) -> Interval:
    return -a[1], -a[0]


def mul(a: Interval, b: Interval) -> Interval:
    """Product of intervals: min / max of the four end products, each rounded outward."""
    p = np.stack([a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]])
    return down(p.min(0)), up(p.max(0))


def scale(c: float, a: Interval) -> Interval:
    """``c * a`` for a float ``c`` (exact as given)."""
    lo, hi = (c * a[0], c * a[1]) if c >= 0 else (c * a[1], c * a[0])
    return down(lo), up(hi)


def square(a: Interval) -> Interval:
    """``a^2`` (tighter than ``mul(a, a)``: no dependency loss, never negative)."""
    lo2, hi2 = a[0] * a[0], a[1] * a[1]
    straddle = (a[0] <= 0) & (a[1] >= 0)
    lo = np.where(straddle, 0.0, down(np.minimum(lo2, hi2)))
    return lo, up(np.maximum(lo2, hi2))


def _gamma(k: int) -> float:
    nu = (k + 2) * U
    return nu / (1.0 - nu)


def matvec(W: np.ndarray, a: Interval, b: np.ndarray | None = None) -> Interval:
    """``W @ a (+ b)`` for a point matrix ``W`` (n, k) and intervals ``a`` of shape (..., k).

    Works on the last axis of ``a`` (any leading batch axes): returns shape (..., n).
    """
    m = 0.5 * (a[0] + a[1])
    r = up(np.maximum(up(a[1] - m), up(m - a[0])))  # radius covering both ends
    absW = np.abs(W)
    y = m @ W.T
    rad = r @ absW.T
    s = np.abs(m) @ absW.T
    slack = up(_gamma(W.shape[1]) * up(s + rad)) + TINY
    rad = up(up(rad * (1.0 + 2.0 * _gamma(W.shape[1]))) + slack)
    if b is not None:
        y = y + b
        rad = up(rad + up(np.abs(y) * U) + TINY)  # the bias addition's rounding
    return down(y - rad), up(y + rad)


def matmul_cols(W: np.ndarray, a: Interval) -> Interval:
    """``W @ a`` for intervals ``a`` of shape (..., k, p): each of the p columns as a matvec."""
    lo, hi = matvec(W, (np.swapaxes(a[0], -1, -2), np.swapaxes(a[1], -1, -2)))
    return np.swapaxes(lo, -1, -2), np.swapaxes(hi, -1, -2)


def tanh(a: Interval) -> Interval:
    """``tanh`` (increasing) from its ends' enclosures :func:`tanh_point` (no libm)."""
    if a[0] is a[1]:
        return tanh_point(a[0])
    return tanh_point(a[0])[0], tanh_point(a[1])[1]


def dtanh(a: Interval, t: Interval) -> Interval:
    """``tanh'(z) = 1 - tanh(z)^2`` on ``z in a``, given ``t = tanh(a)``.

    ``1 - tanh^2`` decreases in ``|z|``: its maximum is at the point of ``a`` nearest 0, its
    minimum at the end farthest from 0; both read off the enclosure ``t``.
    """
    near = np.where(a[0] > 0, np.maximum(t[0], 0.0), np.where(a[1] < 0, np.minimum(t[1], 0.0), 0.0))
    far = np.maximum(np.abs(t[0]), np.abs(t[1]))
    hi = np.minimum(up(1.0 - down(near * near)), 1.0)
    lo = np.maximum(down(1.0 - up(far * far)), 0.0)
    return lo, hi


def contains(a: Interval, x: np.ndarray) -> np.ndarray:
    return (a[0] <= x) & (x <= a[1])


# ---- the elementary functions of a system from equations (ExpressionSystem) -----------------
# sin and cos: see the end of this module (no libm). libm's exp, log, ... are not correctly
# rounded (glibc documents <= 1-2 ulp for the double versions); every end is widened by
# LIBM_REL relative (>= 8 ulp) plus TINY, and, as for tanh in an interval-form proof, the
# boxes that close a proof are re-checked in Arb. A result outside a function's
# domain (log of a box reaching 0 or below, asin beyond [-1, 1], a pole of tan or of 1/x) is
# NaN or unbounded: such a box never closes.

LIBM_REL = 2.0 ** -48


def _wide(lo: np.ndarray, hi: np.ndarray) -> Interval:
    return lo - (np.abs(lo) * LIBM_REL + TINY), hi + (np.abs(hi) * LIBM_REL + TINY)


def _increasing(fn, a: Interval) -> Interval:
    with np.errstate(all="ignore"):
        return _wide(fn(a[0]), fn(a[1]))


def _undefined(mask: np.ndarray, a: Interval) -> Interval:
    """NaN where ``mask`` (the box leaves the function's domain)."""
    return np.where(mask, np.nan, a[0]), np.where(mask, np.nan, a[1])


def exp(a: Interval) -> Interval:
    lo, hi = _increasing(np.exp, a)
    return np.maximum(lo, 0.0), hi


def log(a: Interval) -> Interval:
    return _undefined(a[0] <= 0, _increasing(np.log, a))


def sqrt(a: Interval) -> Interval:
    """IEEE square root is correctly rounded: one step outward suffices."""
    with np.errstate(all="ignore"):
        lo, hi = np.sqrt(np.maximum(a[0], 0.0)), np.sqrt(a[1])
    return _undefined(a[0] < 0, (np.maximum(down(lo), 0.0), up(hi)))


def sinh(a: Interval) -> Interval:
    return _increasing(np.sinh, a)


def atan(a: Interval) -> Interval:
    return _increasing(np.arctan, a)


def asin(a: Interval) -> Interval:
    lo, hi = _increasing(np.arcsin, a)
    return _undefined((a[0] < -1) | (a[1] > 1), (lo, hi))


def acos(a: Interval) -> Interval:
    with np.errstate(all="ignore"):
        lo, hi = _wide(np.arccos(a[1]), np.arccos(a[0]))  # decreasing
    return _undefined((a[0] < -1) | (a[1] > 1), (np.maximum(lo, 0.0), hi))


def cosh(a: Interval) -> Interval:
    """Decreasing then increasing, minimum 1 at 0."""
    with np.errstate(all="ignore"):
        c0, c1 = np.cosh(a[0]), np.cosh(a[1])
    lo, hi = _wide(np.minimum(c0, c1), np.maximum(c0, c1))
    straddle = (a[0] <= 0) & (a[1] >= 0)
    return np.where(straddle, 1.0, np.maximum(lo, 1.0)), hi


def absolute(a: Interval) -> Interval:
    lo = np.where(a[0] >= 0, a[0], np.where(a[1] <= 0, -a[1], 0.0))
    return lo, np.maximum(np.abs(a[0]), np.abs(a[1]))


def sign(a: Interval) -> Interval:
    return np.sign(a[0]), np.sign(a[1])


def _hits(a: Interval, offset: float, period: float) -> np.ndarray:
    """Whether ``[lo, hi]`` may contain a point ``offset + k period`` (k integer), decided with
    slack so that float rounding can only add hits (which widens, never narrows, a result)."""
    t0 = (a[0] - offset) / period
    t1 = (a[1] - offset) / period
    slack = 1e-9 + 1e-12 * np.maximum(np.abs(t0), np.abs(t1))
    with np.errstate(all="ignore"):
        return np.floor(t1 + slack) >= np.ceil(t0 - slack)


def _periodic(which: int, a: Interval, top: float, bottom: float) -> Interval:
    """sin (``which`` 0) / cos (1): the ends' enclosures (:func:`sin_cos_point`, no libm), and
    +-1 where the box may hold a maximum / minimum."""
    e0, e1 = sin_cos_point(a[0])[which], sin_cos_point(a[1])[which]
    lo, hi = np.minimum(e0[0], e1[0]), np.maximum(e0[1], e1[1])
    full = ~((a[1] - a[0]) < 2 * np.pi)  # also NaN / inf ends
    hi = np.where(full | _hits(a, top, 2 * np.pi), 1.0, np.minimum(hi, 1.0))
    lo = np.where(full | _hits(a, bottom, 2 * np.pi), -1.0, np.maximum(lo, -1.0))
    return lo, hi


def sin(a: Interval) -> Interval:
    return _periodic(0, a, 0.5 * np.pi, -0.5 * np.pi)


def cos(a: Interval) -> Interval:
    return _periodic(1, a, 0.0, np.pi)


def tan(a: Interval) -> Interval:
    """Increasing between its poles at ``pi/2 + k pi``; a box that may hold a pole: unbounded."""
    lo, hi = _increasing(np.tan, a)
    pole = ~((a[1] - a[0]) < np.pi) | _hits(a, 0.5 * np.pi, np.pi)
    return np.where(pole, -np.inf, lo), np.where(pole, np.inf, hi)


def reciprocal(a: Interval) -> Interval:
    """``1 / a``; unbounded (-inf, inf) where ``a`` holds 0."""
    zero = (a[0] <= 0) & (a[1] >= 0)
    with np.errstate(all="ignore"):
        lo, hi = down(1.0 / a[1]), up(1.0 / a[0])
    return np.where(zero, -np.inf, lo), np.where(zero, np.inf, hi)


def power_int(a: Interval, n: int) -> Interval:
    """``a ** n`` for an integer ``n``: monotone for odd ``n``, in ``|a|`` for even ``n``.

    ``x ** n`` by libm ``pow`` (glibc: correctly rounded in nearly all cases, < 1 ulp); widened
    by :data:`LIBM_REL` relative as the other libm functions."""
    if n == 0:
        return np.ones_like(a[0]), np.ones_like(a[1])
    if n == 1:
        return a
    if n == 2:
        return square(a)
    if n < 0:
        return reciprocal(power_int(a, -n))
    with np.errstate(all="ignore"):
        if n % 2:
            return _wide(a[0] ** n, a[1] ** n)
        m = absolute(a)
        lo, hi = _wide(m[0] ** n, m[1] ** n)
    return np.maximum(lo, 0.0), hi


def power(a: Interval, p: float) -> Interval:
    """``a ** p`` for a real exponent ``p`` (not an integer) on ``a >= 0``: monotone."""
    with np.errstate(all="ignore"):
        v0, v1 = np.maximum(a[0], 0.0) ** p, a[1] ** p
    lo, hi = _wide(np.minimum(v0, v1), np.maximum(v0, v1))
    return _undefined(a[0] < 0, (np.maximum(lo, 0.0), hi))


# ---- tanh, sin and cos without libm ---------------------------------------------------------
# Enclosures of tanh, sin, cos at float64 points from IEEE 754 basic operations only (each
# correctly rounded), so that a proof does not rest on libm's accuracy: range reduction by
# ln 2 or pi / 2 split into a short head (k * head exact) and a tail enclosed by the two floats
# around it, a Taylor polynomial evaluated by Horner's rule at the reduced point with the a
# priori error bound gamma_{2N} sum |c_n| |r|^n (Higham, Accuracy and Stability, eq. 5.3), the
# coefficients' rounding, the truncation |r|^(N+1) / (N+1)! e^|r| and the reduced point's own
# uncertainty; the heads and tails are checked against Arb in tests/test_certify.py.

LN2_HI = float.fromhex("0x1.62e42fee00000p-1")  # 32 significant bits: k * LN2_HI exact, |k| < 2^21
LN2_LO = (np.nextafter(1.9082149292705877e-10, -np.inf), np.nextafter(1.9082149292705877e-10, np.inf))
PIO2_HI = float.fromhex("0x1.921fb54400000p+0")  # 33 significant bits: exact products, |k| < 2^20
_PIO2_LO_MID = float.fromhex("0x1.0b4611a626331p-34")
PIO2_LO = (np.nextafter(_PIO2_LO_MID, -np.inf), np.nextafter(_PIO2_LO_MID, np.inf))


def _gamma_n(n: int) -> float:
    return n * U / (1.0 - n * U)


def _horner(coeffs, r: np.ndarray) -> np.ndarray:
    """``sum_n coeffs[n] r^n`` in float64 (Horner's rule, highest degree first)."""
    p = np.full_like(r, coeffs[-1])
    for c in coeffs[-2::-1]:
        p = p * r + c
    return p


def _taylor_coefficients(terms) -> list[float]:
    return [float(Fraction(t)) for t in terms]  # each within half an ulp of the exact value


def _reduce(x: np.ndarray, head: float, tail: Interval, step: float):
    """``k = round(x / step)`` and an enclosure ``[r_lo, r_hi]`` of ``x - k (head + tail)``,
    the exact step being ``head + tail`` with ``tail`` enclosed."""
    with np.errstate(all="ignore"):
        k = np.round(x / step)
        t1 = x - k * head  # k * head exact; the subtraction rounded once
        # k * tail for the tail's enclosure 0 < tail[0] <= tail[1]: ends by k's sign
        a, b = k * tail[0], k * tail[1]
        neg = k < 0
        kt_lo, kt_hi = down(np.where(neg, b, a)), up(np.where(neg, a, b))
        return k, down(down(t1) - kt_hi), up(up(t1) - kt_lo)


_EXP_N = 13
_EXP_C = _taylor_coefficients(Fraction(1, math.factorial(n))
                              for n in range(_EXP_N + 1))


def exp_neg_point(u: np.ndarray) -> Interval:
    """An enclosure of ``exp(u)`` for float64 ``u <= 0`` (elementwise), without libm."""
    u = np.asarray(u, dtype=np.float64)
    with np.errstate(all="ignore"):
        uu = np.maximum(u, -700.0)  # below: exp(u) < 2^-1000, enclosed by [0, 2^-999]
        k, r_lo, r_hi = _reduce(uu, LN2_HI, LN2_LO, LN2_HI)
        rm = 0.5 * (r_lo + r_hi)
        rho = up(np.maximum(up(r_hi - rm), up(rm - r_lo)))
        p = _horner(_EXP_C, rm)
        # |r| <= ln 2 / 2 + rounding < 0.36, e^0.36 < 1.44; 0.36^14 / 14! < 1e-17
        err = 1.44 * (_gamma_n(2 * _EXP_N) * (1 + U) + U + 1e-17 + 2.0 * rho)
        err = err * (1 + 2.0 ** -40) + TINY
        ok = (np.abs(rm) < 0.36) & (rho < 1e-10)
        ki = k.astype(np.int64)
        lo = np.ldexp(np.maximum(down(p - err), 0.0), ki)  # exact: no subnormal result
        hi = np.ldexp(up(p + err), ki)
    small = u < -700.0
    lo = np.where(small, 0.0, lo)
    hi = np.where(small, 2.0 ** -999, hi)
    bad = ~(ok | small)  # (never for finite u <= 0) NaN: nothing closes on it
    if bad.any():
        lo, hi = np.where(bad, np.nan, lo), np.where(bad, np.nan, hi)
    return lo, hi


def tanh_point(x: np.ndarray) -> Interval:
    """An enclosure of ``tanh(x)`` at float64 points, without libm: ``tanh |x| =
    (1 - E) / (1 + E)``, ``E = exp(-2 |x|)`` (:func:`exp_neg_point`), odd in ``x``."""
    x = np.asarray(x, dtype=np.float64)
    ax = np.abs(x)
    E_lo, E_hi = exp_neg_point(-2.0 * ax)  # 2 |x| is exact (no overflow for |x| < 1e308)
    with np.errstate(all="ignore"):
        lo = np.maximum(down(down(1.0 - E_hi) / up(1.0 + E_hi)), 0.0)
        hi = np.minimum(up(up(1.0 - E_lo) / down(1.0 + E_lo)), 1.0)
    neg = x < 0
    return np.where(neg, -hi, lo), np.where(neg, -lo, hi)


_SIN_N, _COS_N = 23, 22  # odd / even degrees; |r| <= pi / 4 + rounding < 0.79
_SIN_C = _taylor_coefficients(
    0 if n % 2 == 0 else Fraction((-1) ** (n // 2), math.factorial(n))
    for n in range(_SIN_N + 1))
_COS_C = _taylor_coefficients(
    0 if n % 2 else Fraction((-1) ** (n // 2), math.factorial(n))
    for n in range(_COS_N + 1))


def sin_cos_point(x: np.ndarray) -> tuple[Interval, Interval]:
    """Enclosures of ``sin(x)`` and ``cos(x)`` at float64 points with ``|x| < 2^19``, without
    libm (larger or non-finite ``x``: ``[-1, 1]``)."""
    x = np.asarray(x, dtype=np.float64)
    with np.errstate(all="ignore"):
        k, r_lo, r_hi = _reduce(x, PIO2_HI, PIO2_LO, PIO2_HI)
        rm = 0.5 * (r_lo + r_hi)
        rho = up(np.maximum(up(r_hi - rm), up(rm - r_lo)))
        s, c = _horner(_SIN_C, rm), _horner(_COS_C, rm)
        # sum |c_n| |r|^n <= e^|r| < e^0.79 < 2.21; truncation 0.79^24 / 24! < 1e-26; the
        # reduced point's uncertainty: |sin'|, |cos'| <= 1
        err = 2.21 * (_gamma_n(2 * _SIN_N) * (1 + U) + U) + 1e-26 + rho
        err = err * (1 + 2.0 ** -40) + TINY
        ok = (np.abs(x) < 2.0 ** 19) & (np.abs(rm) < 0.79) & (rho < 1e-10)
        q = np.mod(k, 4).astype(np.int64)
    S = (down(s - err), up(s + err))
    C = (down(c - err), up(c + err))
    # sin(r + q pi/2): q = 0: sin r, 1: cos r, 2: -sin r, 3: -cos r; cos: cos r, -sin r, -cos r, sin r
    sin_lo = np.choose(q, [S[0], C[0], -S[1], -C[1]], mode="clip")
    sin_hi = np.choose(q, [S[1], C[1], -S[0], -C[0]], mode="clip")
    cos_lo = np.choose(q, [C[0], -S[1], -C[1], S[0]], mode="clip")
    cos_hi = np.choose(q, [C[1], -S[0], -C[0], S[1]], mode="clip")
    clip = lambda a, b: (np.where(ok, np.maximum(a, -1.0), -1.0),  # noqa: E731
                         np.where(ok, np.minimum(b, 1.0), 1.0))
    return clip(sin_lo, sin_hi), clip(cos_lo, cos_hi)
