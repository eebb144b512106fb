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
- ``tanh`` from libm is not correctly rounded; glibc documents at most 2 ulp. We widen by
  :data:`TANH_REL` relative (8 ulp) and clip to [-1, 1]; the boxes that close a proof are re-checked with
  Arb (python-flint), whose enclosures are rigorous, in :mod:`zubov_exp.certify.recheck`.
"""

from __future__ import annotations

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
    """``tanh`` (increasing) with the libm error covered by :data:`TANH_REL`."""
    t0, t1 = np.tanh(a[0]), np.tanh(a[1])
    lo = np.maximum(t0 - (np.abs(t0) * TANH_REL + TINY), -1.0)
    hi = np.minimum(t1 + (np.abs(t1) * TANH_REL + TINY), 1.0)
    return lo, hi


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
# libm's exp, log, sin, ... are not correctly rounded (glibc documents <= 1-2 ulp for the
# double versions); every end is widened by LIBM_REL relative (>= 8 ulp) plus TINY, and, as for
# tanh, the boxes that close a proof are re-checked in Arb. A result outside a function's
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


def _periodic(fn, a: Interval, top: float, bottom: float) -> Interval:
    """sin / cos: the ends' values, and +-1 where the box may hold a maximum / minimum."""
    with np.errstate(all="ignore"):
        v0, v1 = fn(a[0]), fn(a[1])
    lo, hi = _wide(np.minimum(v0, v1), np.maximum(v0, v1))
    full = ~((a[1] - a[0]) < 2 * np.pi)  # also NaN / inf ends
    hi = np.where(full | _hits(a, top, 2 * np.pi), 1.0, np.minimum(hi, 1.0))
    lo = np.where(full | _hits(a, bottom, 2 * np.pi), -1.0, np.maximum(lo, -1.0))
    return lo, hi


def sin(a: Interval) -> Interval:
    return _periodic(np.sin, a, 0.5 * np.pi, -0.5 * np.pi)


def cos(a: Interval) -> Interval:
    return _periodic(np.cos, a, 0.0, np.pi)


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
