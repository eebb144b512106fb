"""Interval vector fields and quadratic Lyapunov regions for the formal certificate.

A formal certificate needs ``f`` in interval arithmetic and a region around the equilibrium
where a quadratic Lyapunov function of the linearisation provably works, with the remainder of
the nonlinearity bounded rigorously. Both are written out per system here (one class each);
the quadratic region's inequality is checked in Arb (python-flint) when it is installed, in
outward-rounded float64 otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zubov_exp.certify import interval as ia


@dataclass(frozen=True)
class QuadraticRegion:
    """``Omega = {x : x' P x <= r}``, on which ``d/dt x'Px < 0`` except at the equilibrium."""

    P: np.ndarray
    r: float
    proof: dict

    def contains_boxes(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Whether each box lies in Omega: its corners do (Omega is convex); outward rounded."""
        inside = np.ones(len(lo), dtype=bool)
        for corner in ((lo[:, 0], lo[:, 1]), (lo[:, 0], hi[:, 1]), (hi[:, 0], lo[:, 1]),
                       (hi[:, 0], hi[:, 1])):
            x = [ia.point(c) for c in corner]
            q = ia.scale(self.P[0, 0], ia.square(x[0]))
            q = ia.add(q, ia.scale(2.0 * self.P[0, 1], ia.mul(x[0], x[1])))
            q = ia.add(q, ia.scale(self.P[1, 1], ia.square(x[1])))
            inside &= q[1] <= self.r
        return inside


class VanDerPolField:
    """``x1' = -x2``, ``x2' = x1 - mu (1 - x1^2) x2`` (``zubov_exp.systems.vdp``)."""

    def __init__(self, system):
        self.mu = float(system.mu)

    def interval(self, lo: np.ndarray, hi: np.ndarray):
        x1, x2 = (lo[:, 0], hi[:, 0]), (lo[:, 1], hi[:, 1])
        f1 = ia.neg(x2)
        one_minus = ia.sub(ia.point(np.ones_like(lo[:, 0])), ia.square(x1))
        f2 = ia.sub(x1, ia.scale(self.mu, ia.mul(one_minus, x2)))
        return (np.stack([f1[0], f2[0]], 1), np.stack([f1[1], f2[1]], 1))

    def quadratic_region(self, safety: float = 0.98) -> QuadraticRegion:
        """P from ``A'P + PA = -I`` (A the Jacobian at 0), r from a rigorous remainder bound.

        With ``g(x) = f(x) - A x = (0, mu x1^2 x2)`` and ``Q = -(A'P + PA)`` recomputed from the
        rounded P, ``d/dt x'Px = -x'Qx + 2 mu x1^2 x2 (P12 x1 + P22 x2)``. On Omega,
        ``x1^2 <= r (P^-1)_11`` and ``|x2 (P12 x1 + P22 x2)| <= |p_2| |x|^2``, so the derivative
        is ``<= -(lambda_min(Q) - 2 mu r (P^-1)_11 |p_2|) |x|^2 < 0`` for
        ``r < lambda_min(Q) / (2 mu (P^-1)_11 |p_2|)``; we take ``safety`` times that bound.
        """
        from scipy.linalg import solve_continuous_lyapunov

        mu = self.mu
        A = np.array([[0.0, -1.0], [1.0, -mu]])
        P = solve_continuous_lyapunov(A.T, -np.eye(2))
        P = 0.5 * (P + P.T)
        r_max, lam, pinv11, p2 = _vdp_radius_bound(P, mu)
        r = safety * r_max
        if not (r > 0 and lam > 0):
            raise ValueError(f"vdp (mu = {mu}): no quadratic Lyapunov region (lambda_min(Q) = {lam})")
        return QuadraticRegion(P, float(r), {
            "P": P.tolist(), "r": float(r), "lambda_min_Q_lower": lam, "Pinv_11_upper": pinv11,
            "norm_p2_upper": p2, "remainder": "g = (0, mu x1^2 x2)", "checked_with": _BACKEND})


try:  # Arb ball arithmetic for the 2 x 2 algebra of the quadratic region
    import flint

    _BACKEND = f"python-flint {flint.__version__} (arb)"
except ImportError:  # pragma: no cover - flint is a dependency; float fallback kept sound
    flint = None
    _BACKEND = "float64 (outward rounded)"


def _vdp_radius_bound(P: np.ndarray, mu: float) -> tuple[float, float, float, float]:
    """Lower bound on ``r_max``, lower bound on lambda_min(Q), upper bounds on the rest."""
    if flint is None:  # pragma: no cover
        raise ImportError("python-flint is needed for the quadratic region's bound")
    a = flint.arb
    p11, p12, p22, m = a(P[0, 0]), a(P[0, 1]), a(P[1, 1]), a(mu)
    # A = [[0, -1], [1, -mu]];  Q = -(A'P + PA)
    q11 = -(2 * p12)
    q12 = -((-1) * p11 + p22 - m * p12)
    q22 = -(-2 * p12 - 2 * m * p22)
    # lambda_min(Q) = (tr - sqrt((q11 - q22)^2 + 4 q12^2)) / 2; the square root of the ball's
    # upper end (the ball may reach below 0, where arb's sqrt is undefined)
    disc = (q11 - q22) ** 2 + 4 * q12 * q12
    root = a(disc.upper()).sqrt()
    lam = a((q11 + q22 - root).lower()) / 2
    detP = p11 * p22 - p12 * p12
    pinv11 = p22 / detP
    p2 = (p12 * p12 + p22 * p22).sqrt()
    r = lam / (2 * m * pinv11 * p2)
    lo = lambda x: float(x.lower())  # noqa: E731
    hi = lambda x: float(x.upper())  # noqa: E731
    return lo(r), lo(lam), hi(pinv11), hi(p2)


FIELDS = {"vdp": VanDerPolField}


def field_for(system):
    """The interval field for ``system``; ``ValueError`` for systems without one."""
    cls = FIELDS.get(getattr(system, "name", None))
    if cls is None:
        raise ValueError(f"formal certificates are implemented for systems {sorted(FIELDS)}, "
                         f"got {getattr(system, 'name', system)!r}")
    return cls(system)
