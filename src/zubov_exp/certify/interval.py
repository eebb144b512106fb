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
