"""Interval vector fields and quadratic Lyapunov regions for the formal certificate.

A formal certificate needs ``f`` in interval arithmetic and a region around the equilibrium
where a quadratic Lyapunov function of the linearisation provably works, with the remainder of
the nonlinearity bounded rigorously. Both are written out per system here (one class each), or,
for a system from equations, derived from its sympy expressions (:class:`ExpressionField`);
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
    #: enclosure ``(lo, hi)`` (each ``(2,)``) of the equilibrium x_e when Omega is
    #: ``{(x - x_e)' P (x - x_e) <= r}``; None: x_e = 0 (vdp)
    center: tuple | None = None

    @property
    def center_point(self) -> np.ndarray:
        """x_e as float64 (the middle of its enclosure; zeros without a center)."""
        if self.center is None:
            return np.zeros(self.P.shape[0])
        return 0.5 * (np.asarray(self.center[0]) + np.asarray(self.center[1]))

    def contains_boxes(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Whether each box lies in Omega: its corners do (Omega is convex); outward rounded."""
        inside = np.ones(len(lo), dtype=bool)
        for corner in ((lo[:, 0], lo[:, 1]), (lo[:, 0], hi[:, 1]), (hi[:, 0], lo[:, 1]),
                       (hi[:, 0], hi[:, 1])):
            x = [ia.point(c) for c in corner]
            if self.center is not None:
                x = [ia.sub(x[i], (self.center[0][i], self.center[1][i])) for i in range(2)]
            q = ia.scale(self.P[0, 0], ia.square(x[0]))
            q = ia.add(q, ia.scale(2.0 * self.P[0, 1], ia.mul(x[0], x[1])))
            q = ia.add(q, ia.scale(self.P[1, 1], ia.square(x[1])))
            inside &= q[1] <= self.r
        return inside


class VanDerPolField:
    """``x1' = -x2``, ``x2' = x1 - mu (1 - x1^2) x2`` (``zubov_exp.systems.vdp``)."""

    def __init__(self, system):
        self.mu = float(system.mu)

    def arb_f(self, X):
        """``f`` on Arb balls ``X = [x1, x2]`` (the Arb re-check)."""
        import flint

        x1, x2 = X
        mu = flint.arb(self.mu)
        return [-x2, x1 - mu * (1 - x1 * x1) * x2]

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


class ExpressionField:
    """The field of a 2-D system from equations (:class:`zubov_exp.systems.ExpressionSystem`).

    Built from the system's exact sympy expressions (``system.symbolic``): the interval
    extension of ``f`` (:func:`.symbolic.interval_function`), ``f`` on Arb balls for the
    re-check, and a quadratic Lyapunov region from the Jacobian at x_e and a rigorous bound on
    the Hessian of ``f`` (:meth:`quadratic_region`).
    """

    def __init__(self, system):
        from zubov_exp.certify.symbolic import arb_function, interval_function

        sym = system.symbolic
        if len(sym.states) != 2:
            raise ValueError(f"formal certificates are 2-D; system {system.name!r} has "
                             f"{len(sym.states)} states")
        self.system, self.sym = system, sym
        self._F = [interval_function(e, sym.states, sym.params) for e in sym.f]
        self._arb = [arb_function(e, sym.states, sym.params) for e in sym.f]
        self._J = [[interval_function(sym.jacobian[i, j], sym.states, sym.params)
                    for j in range(2)] for i in range(2)]
        enc = [interval_function(e, [], {})([]) for e in sym.equilibrium]
        self.center = (np.array([float(c[0]) for c in enc]), np.array([float(c[1]) for c in enc]))

    def interval(self, lo: np.ndarray, hi: np.ndarray):
        X = [(lo[:, 0], hi[:, 0]), (lo[:, 1], hi[:, 1])]
        out = [F(X) for F in self._F]
        return np.stack([o[0] for o in out], 1), np.stack([o[1] for o in out], 1)

    def arb_f(self, X):
        return [g(X) for g in self._arb]

    def jacobian_interval(self, lo: np.ndarray, hi: np.ndarray):
        """Enclosure ``(J_lo, J_hi)`` (B, 2, 2) of ``d f_i / d x_j`` on the boxes (the sympy
        Jacobian's interval extension)."""
        X = [(lo[:, 0], hi[:, 0]), (lo[:, 1], hi[:, 1])]
        out = [[F(X) for F in row] for row in self._J]
        return (np.stack([np.stack([o[0] for o in row], 1) for row in out], 1),
                np.stack([np.stack([o[1] for o in row], 1) for row in out], 1))

    def quadratic_region(self, n_sub: int = 8, steps: int = 24,
                         grow: bool = True) -> QuadraticRegion:
        """``Omega = {d' P d <= r}``, ``d = x - x_e``, with ``d/dt d'Pd < 0`` on it but at x_e.

        With ``A`` the Jacobian at x_e (exact, in Arb), ``P`` from ``A'P + PA = -I`` (float64,
        symmetrised) and ``Q = -(A'P + PA)`` recomputed from that P in Arb: f(x_e) = 0 exactly
        (checked in sympy) and Taylor's theorem give ``|g_i(x)| <= |H_i|_2 / 2 |d|^2`` for
        ``g = f(x) - A d`` on a convex set B holding Omega (``H_i`` the Hessian of ``f_i``, its
        entries enclosed in Arb on an ``n_sub x n_sub`` grid of B, the bounding box of Omega).
        So ``2 d'P g <= K |d|^3`` with ``K = sum_i |p_i| |H_i|_2`` (``p_i`` the rows of P),
        ``d/dt d'Pd <= -|d|^2 (lambda_min(Q) - K |d|)`` and, on Omega,
        ``|d|^2 <= r / lambda_min(P)``: it is negative for ``d != 0`` when
        ``r < lambda_min(P) (lambda_min(Q) / K)^2``. r: the largest found by bisection
        (``steps``) for which that holds with K taken on its own B, at most the r whose B
        spans the system's region.

        ``grow``: then a larger r by :func:`grow_quadratic_region` (``dq/dt < 0`` proven by
        interval branch and bound, Arb re-checked, on the annulus between the Taylor bound's r
        and the largest ellipse whose bounding box lies in the system's region box), recorded
        under ``proof["annulus"]``; the Taylor bound's region is small where ``f``'s Hessian
        bound is loose (the region and its level ``c0`` are where the formal proof starts).
        """
        import flint
        import sympy as sp
        from scipy.linalg import solve_continuous_lyapunov

        from zubov_exp.certify.symbolic import arb_function, arb_number

        sym, name = self.sym, self.system.name
        _require_exact_equilibrium(sym, name)
        xe = [arb_number(e) for e in sym.equilibrium]
        A = [[arb_function(sym.jacobian[i, j], sym.states, sym.params)(xe) for j in range(2)]
             for i in range(2)]
        A_mid = np.array([[float(a.mid()) for a in row] for row in A])
        P = solve_continuous_lyapunov(A_mid.T, -np.eye(2))
        P = 0.5 * (P + P.T)
        Pa = [[flint.arb(float(P[i, j])) for j in range(2)] for i in range(2)]
        Q = [[-sum((A[k][i] * Pa[k][j] + Pa[i][k] * A[k][j] for k in range(2)), flint.arb(0))
              for j in range(2)] for i in range(2)]
        q12 = Q[0][1].union(Q[1][0])
        lam_Q = _lambda_min(Q[0][0], q12, Q[1][1])
        lam_P = _lambda_min(Pa[0][0], Pa[0][1], Pa[1][1])
        norm_P = _lambda_max(Pa[0][0], Pa[0][1], Pa[1][1])
        if not (lam_Q > 0 and lam_P > 0):
            eig = np.linalg.eigvals(A_mid)
            raise ValueError(f"system {name!r}: no quadratic Lyapunov region: the Jacobian at "
                             f"x_e has eigenvalues {np.round(eig, 6).tolist()} (all need "
                             "real part < 0)")
        prow = [(Pa[i][0] ** 2 + Pa[i][1] ** 2).sqrt() for i in range(2)]
        det = Pa[0][0] * Pa[1][1] - Pa[0][1] * Pa[0][1]
        pinv = [float((Pa[1][1] / det).upper()), float((Pa[0][0] / det).upper())]
        hess = [[[arb_function(sp.diff(e, a, b), sym.states, sym.params) for b in sym.states]
                 for a in sym.states] for e in sym.f]
        span = self.system.region.high - self.system.region.low
        r_cap = float(min(span[i] ** 2 / pinv[i] for i in range(2)))

        def halfwidths(r):
            return [float(flint.arb(r * pinv[i]).sqrt().upper()) for i in range(2)]

        def r_max(K):
            if K == 0:
                return np.inf
            if not np.isfinite(K):
                return 0.0
            return float((lam_P * (lam_Q / K) ** 2).lower())

        def ok(r):
            K = _hessian_bound(hess, prow, self.center, halfwidths(r), n_sub)
            return r <= r_max(K), K

        good, K_good = _largest_taylor_r(ok, r_max, r_cap, steps, name)
        lo = lambda x: float(x.lower())  # noqa: E731
        hi = lambda x: float(x.upper())  # noqa: E731
        region = QuadraticRegion(P, float(good), {
            "P": P.tolist(), "r": float(good), "center": [c.tolist() for c in self.center],
            "A": A_mid.tolist(), "lambda_min_Q_lower": lo(lam_Q), "lambda_min_P_lower": lo(lam_P),
            "norm_P_upper": hi(norm_P), "hessian_bound_K_upper": K_good,
            "omega_halfwidths_upper": halfwidths(good),
            "remainder": "2 d'P (f(x) - A d) <= K |d|^3, K = sum_i |p_i| |H_i|_2 (Taylor; "
                         "Hessians in Arb)",
            "checked_with": _BACKEND}, center=self.center)
        if not grow:
            return region
        low, high = self.system.region.low, self.system.region.high
        room = np.minimum(self.center[0] - low, high - self.center[1])
        if not np.all(room > 0):
            return region
        r_fit = float(min(room[i] ** 2 / pinv[i] for i in range(2)))
        if not r_fit > region.r:
            return region
        return grow_quadratic_region(self, region, r_fit, halfwidths)


def _require_exact_equilibrium(sym, name: str) -> None:
    """The formal certificate's Taylor bound needs ``f(x_e) = 0`` exactly (sympy)."""
    import sympy as sp

    at = dict(zip(sym.states, sym.equilibrium))
    for i, e in enumerate(sym.f):
        v = sp.simplify(e.subs(sym.params).subs(at))
        if v != 0:
            raise ValueError(
                f"system {name!r}: the formal certificate needs f(x_e) = 0 exactly, but "
                f"f[{i}](x_e) simplifies to {v} (~{float(sp.N(v)):.3g}); give the "
                "equilibrium exactly (its entries may be expressions such as 'pi/3')")


def _hessian_bound(hess, prow, center, w, n_sub: int) -> float:
    """``K = sum_i |p_i| |H_i|_2`` on the box ``center +- w``: each Hessian entry enclosed in
    Arb on an ``n_sub x n_sub`` grid of it, ``|H_i|_2`` at most the spectral norm of the
    entries' bounds; ``inf`` where an enclosure is not finite."""
    import flint

    edges = [np.linspace(center[0][i] - w[i], center[1][i] + w[i], n_sub + 1) for i in range(2)]
    edges = [(down_(e[0]),) + tuple(e[1:-1]) + (up_(e[-1]),) for e in edges]
    top = np.zeros((2, 2, 2))
    for a in range(n_sub):
        for b in range(n_sub):
            X = [flint.arb(edges[0][a]).union(flint.arb(edges[0][a + 1])),
                 flint.arb(edges[1][b]).union(flint.arb(edges[1][b + 1]))]
            for i in range(2):
                for j in range(2):
                    for k in range(j, 2):
                        h = abs(hess[i][j][k](X))
                        u = float(h.upper()) if h.is_finite() else np.inf
                        top[i, j, k] = top[i, k, j] = max(top[i, j, k], u)
    if not np.all(np.isfinite(top)):
        return np.inf
    S = flint.arb(0)
    for i in range(2):
        m = [flint.arb(float(v)) for v in (top[i, 0, 0], top[i, 0, 1], top[i, 1, 1])]
        S += prow[i] * _lambda_max(*m)
    return float(S.upper())


def _largest_taylor_r(ok, r_max, r_cap: float, steps: int, name: str) -> tuple[float, float]:
    """The largest r (and its K) for which ``ok(r)`` holds: ``r_cap`` if it does, else shrink
    until one passes, then bisect ``steps`` times between it and the least that failed."""
    good, bad, K_good = 0.0, r_cap, None
    passed, K = ok(r_cap)
    if passed:
        return r_cap, K
    r = r_cap
    for _ in range(60):  # shrink until one passes
        r = min(0.98 * r_max(K), 0.5 * r) if np.isfinite(K) else 0.5 * r
        passed, K = ok(r)
        if passed:
            good, K_good = r, K
            break
        bad = r
    if not good:
        raise ValueError(f"system {name!r}: no quadratic Lyapunov region found (the "
                         f"Hessian bound stays too large down to r = {r:.3g})")
    for _ in range(steps):  # between the largest r that passed and the least that failed
        mid = float(np.sqrt(good * bad))
        passed, K = ok(mid)
        if passed:
            good, K_good = mid, K
        else:
            bad = mid
    return good, K_good


def _quadratic_intervals(P, center, lo, hi, fld=None):
    """Outward enclosures on the boxes ``[lo, hi]`` of ``q = d'Pd`` (``d = x - x_e``, x_e in
    the enclosure ``center``) and, with ``fld``, of ``dq/dt = 2 d'P f(x)`` (natural form)."""
    d = [ia.sub((lo[:, i], hi[:, i]), (np.full(len(lo), center[0][i]),
                                        np.full(len(lo), center[1][i]))) for i in range(2)]
    q = ia.add(ia.add(ia.scale(P[0, 0], ia.square(d[0])),
                      ia.scale(2.0 * P[0, 1], ia.mul(d[0], d[1]))),
               ia.scale(P[1, 1], ia.square(d[1])))
    if fld is None:
        return q, None
    F_lo, F_hi = fld.interval(lo, hi)
    Pd = [ia.add(ia.scale(P[i, 0], d[0]), ia.scale(P[i, 1], d[1])) for i in range(2)]
    dq = ia.add(ia.mul(Pd[0], (F_lo[:, 0], F_hi[:, 0])), ia.mul(Pd[1], (F_lo[:, 1], F_hi[:, 1])))
    return q, ia.scale(2.0, dq)


def grow_quadratic_region(fld, region: "QuadraticRegion", r_cap: float, halfwidths, *,
                          initial: int = 16, min_width: float | None = None,
                          max_boxes: int = 400_000, batch: int = 8192,
                          recheck: bool = True) -> "QuadraticRegion":
    """A larger ``Omega = {d'Pd <= R}`` (``R >= region.r``, at most ``r_cap``): ``dq/dt < 0``
    proven by interval branch and bound on the annulus ``{region.r <= q <= R}``.

    ``region`` (``q <= r_in``) is proven analytically (:meth:`ExpressionField.quadratic_region`);
    outside it the Taylor bound is loose, while ``dq/dt = 2 d'P f(x)`` on a box (the interval
    extension of ``f``) is tight once the box is small against its distance from x_e. The
    bounding box of ``{q <= r_cap}`` (``halfwidths(r)``: rigorous half-sides, around the
    enclosure of x_e) is split, lowest ``q`` first as in the formal certificate's search, until
    every box has ``q_hi < r_in`` (inside the proven region), ``dq/dt`` below 0, or ``q_lo``
    above the cap; a box of side ``<= min_width`` (default 1e-3 of the largest half-side) that
    is none of these caps ``R`` below its ``q_lo``. Then ``dq/dt < 0`` on
    ``{q <= R} \\ {x_e}``, so that set is forward invariant and in the DOA. ``recheck``: every
    final box's condition again in Arb (python-flint); a failure raises ``ValueError``.
    Returns ``region`` unchanged where no larger ``R`` is proven.
    """
    import time

    from zubov_exp.certify.bounds import quarter

    t0 = time.perf_counter()
    P, r_in, center = region.P, float(region.r), region.center
    w = np.asarray(halfwidths(r_cap), float)
    B_lo = np.array([down_(center[0][i] - w[i]) for i in range(2)])
    B_hi = np.array([up_(center[1][i] + w[i]) for i in range(2)])
    if min_width is None:
        min_width = 1e-3 * float(w.max())
    g0, g1 = np.linspace(B_lo[0], B_hi[0], initial + 1), np.linspace(B_lo[1], B_hi[1], initial + 1)
    g0[-1], g1[-1] = B_hi[0], B_hi[1]
    a, b = (v.ravel() for v in np.meshgrid(np.arange(initial), np.arange(initial), indexing="ij"))
    new_lo, new_hi = np.stack([g0[a], g1[b]], 1), np.stack([g0[a + 1], g1[b + 1]], 1)
    cap, n_boxes, stuck = float(r_cap), 0, 0
    capped_by = None
    leaves = []  # (lo, hi): every box no longer split, for the re-check
    pool_lo, pool_hi, pool_q = np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0)
    while True:
        n_boxes += len(new_lo)
        (q_lo, q_hi), (_, dq_hi) = _quadratic_intervals(P, center, new_lo, new_hi, fld)
        done = (q_hi < r_in) | (dq_hi < 0) | (q_lo > cap)
        small = ~done & ((new_hi - new_lo).max(1) <= min_width)
        if small.any():
            j = int(np.nonzero(small)[0][np.argmin(q_lo[small])])
            if q_lo[j] < cap:
                cap = float(q_lo[j])
                capped_by = {"q_lo": cap, "box_low": new_lo[j].tolist(),
                             "box_high": new_hi[j].tolist(), "dq_hi": float(dq_hi[j])}
            stuck += int(small.sum())
        fin = done | small
        leaves.append((new_lo[fin], new_hi[fin]))
        pool_lo = np.concatenate([pool_lo, new_lo[~fin]])
        pool_hi = np.concatenate([pool_hi, new_hi[~fin]])
        pool_q = np.concatenate([pool_q, q_lo[~fin]])
        below = np.nonzero(pool_q <= cap)[0]
        if below.size == 0 or n_boxes > max_boxes or cap <= r_in:
            break
        take = below[np.argsort(pool_q[below])[:batch]]
        rest = np.ones(len(pool_q), bool)
        rest[take] = False
        new_lo, new_hi = quarter(pool_lo[take], pool_hi[take])
        pool_lo, pool_hi, pool_q = pool_lo[rest], pool_hi[rest], pool_q[rest]
    if below.size:  # out of boxes: R below every box still open
        cap = min(cap, float(pool_q.min()))
    leaves.append((pool_lo, pool_hi))
    R = float(down_(cap))
    info = {"method": "interval branch and bound of dq/dt = 2 d'P f(x) on the annulus "
                      "{r_inner <= q <= r}", "r_inner": r_in, "r_cap": float(r_cap),
            "n_boxes": int(n_boxes), "n_stuck": int(stuck), "min_width": float(min_width),
            "capped_by": capped_by, "seconds": time.perf_counter() - t0}
    if not R > r_in:
        return region
    lo = np.concatenate([v[0] for v in leaves])
    hi = np.concatenate([v[1] for v in leaves])
    if recheck:
        info["recheck"] = _recheck_annulus(fld, P, center, r_in, R, lo, hi)
    info["seconds"] = time.perf_counter() - t0
    proof = {**region.proof, "r": R, "omega_halfwidths_upper": list(map(float, halfwidths(R))),
             "annulus": info}
    return QuadraticRegion(P, R, proof, center=center)


def _recheck_annulus(fld, P, center, r_in, R, lo, hi) -> dict:
    """Arb re-check of :func:`grow_quadratic_region`'s boxes: each has ``q > R``, ``q < r_in``
    or ``dq/dt < 0`` in ball arithmetic; the boxes cover the search box, so this re-proves
    ``dq/dt < 0`` on ``{r_in <= q <= R}``. Raises ``ValueError`` naming a failing box."""
    from zubov_exp.certify.recheck import _split_and_check

    a = flint.arb
    Pa = [[a(float(P[i, j])) for j in range(2)] for i in range(2)]
    xe = [a(float(center[0][i])).union(a(float(center[1][i]))) for i in range(2)]
    R_, r_ = a(R), a(r_in)

    def check(lo, hi):
        mid, rad = 0.5 * (lo + hi), np.maximum(hi - 0.5 * (lo + hi), 0.5 * (lo + hi) - lo)
        ok = np.zeros(len(lo), bool)
        for j in range(len(lo)):
            X = [a(float(mid[j, i]), float(rad[j, i]) * (1 + 2.0 ** -50)) for i in range(2)]
            d = [X[i] - xe[i] for i in range(2)]
            q = Pa[0][0] * d[0] ** 2 + 2 * Pa[0][1] * d[0] * d[1] + Pa[1][1] * d[1] ** 2
            if q > R_ or q < r_:
                ok[j] = True
                continue
            f = fld.arb_f(X)
            dq = 2 * ((Pa[0][0] * d[0] + Pa[0][1] * d[1]) * f[0]
                      + (Pa[1][0] * d[0] + Pa[1][1] * d[1]) * f[1])
            ok[j] = bool(dq < 0)
        return ok

    out = _split_and_check(check, lo, hi, chunk=4096, max_split=3)
    if out["n_failed"]:
        raise ValueError(f"quadratic region: the Arb re-check of dq/dt < 0 on the annulus "
                         f"{{{r_in:.4g} <= q <= {R:.6g}}} failed on {out['n_failed']} of "
                         f"{out['n_checked']} boxes")
    return out


def down_(v: float) -> float:
    return float(ia.down(np.array(v)))


def up_(v: float) -> float:
    return float(ia.up(np.array(v)))


def _lambda_min(a, b, c):
    """Lower bound (an arb) on the smaller eigenvalue of the symmetric ``[[a, b], [b, c]]``."""
    root = flint.arb(((a - c) ** 2 + 4 * b * b).upper()).sqrt()
    return flint.arb((a + c - root).lower()) / 2


def _lambda_max(a, b, c):
    """Upper bound (an arb) on the larger eigenvalue of the symmetric ``[[a, b], [b, c]]``."""
    root = flint.arb(((a - c) ** 2 + 4 * b * b).upper()).sqrt()
    return flint.arb((a + c + root).upper()) / 2


FIELDS = {"vdp": VanDerPolField}


def field_for(system):
    """The interval field for ``system``; ``ValueError`` for systems without one.

    A system from equations (one with ``symbolic``, :class:`ExpressionField`), else by name."""
    if getattr(system, "symbolic", None) is not None:
        return ExpressionField(system)
    cls = FIELDS.get(getattr(system, "name", None))
    if cls is None:
        raise ValueError(f"formal certificates are implemented for systems {sorted(FIELDS)} "
                         f"and 2-D systems from equations (ExpressionSystem), "
                         f"got {getattr(system, 'name', system)!r}")
    return cls(system)
