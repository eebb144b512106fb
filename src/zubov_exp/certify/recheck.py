"""Re-check, in Arb ball arithmetic (python-flint), every box that closes a formal proof.

The float64 branch and bound (:mod:`.bounds`) is outward rounded (with ``tanh``, ``sin``,
``cos`` enclosed without libm, but a field's other elementary functions from libm widened by
``interval.LIBM_REL``); an independent second computation: the same enclosures (natural and mean-value form of
``V_NN``, interval forward-mode gradient, ``grad V_NN . f``, the corners of the box in the
quadratic region) are recomputed with Arb, whose ``tanh`` and arithmetic are rigorous, and the
closing condition of each box is tested again. Matrix products run in C (``arb_mat``); the
elementwise steps loop in Python, so this costs about a millisecond per box.
"""

from __future__ import annotations

import time

import numpy as np


def _mat(rows):
    import flint

    return flint.arb_mat(rows)


def _elementwise(M, fn):
    import flint

    r, c = M.nrows(), M.ncols()
    return flint.arb_mat([[fn(M[i, j]) for j in range(c)] for i in range(r)])


def _elementwise2(A, Bm, fn):
    import flint

    r, c = A.nrows(), A.ncols()
    return flint.arb_mat([[fn(A[i, j], Bm[i, j]) for j in range(c)] for i in range(r)])


def _add_bias(Z, b):
    import flint

    r, c = Z.nrows(), Z.ncols()
    bb = [flint.arb(float(v)) for v in b]
    return flint.arb_mat([[Z[i, j] + bb[i] for j in range(c)] for i in range(r)])


def _dtanh(z):
    """``1 - tanh^2`` on the ball ``z``, from its ends (monotone in ``|z|``): tighter than
    ``1 - t * t`` on ``t = tanh(z)``, which loses the dependency."""
    import flint

    lo, hi = z.lower(), z.upper()
    if lo > 0:
        near, far = lo, hi
    elif hi < 0:
        near, far = hi, lo
    else:
        near, far = flint.arb(0), max(abs(lo), abs(hi))
    return (1 - near.tanh() ** 2).union(1 - far.tanh() ** 2)


def _forward(net, X, with_grad: bool):
    """X: list over input dims of lists of arb (one per box). Returns V row, grads."""
    import flint

    dim = len(X)
    H = _mat([[(x - float(net.center[d])) / float(net.halfwidth[d]) for x in X[d]]
              for d in range(dim)])
    nb = len(X[0])
    J = None
    if with_grad:
        J = []
        for d in range(dim):
            inv = flint.arb(1) / float(net.halfwidth[d])
            J.append(_mat([[inv if i == d else flint.arb(0) for _ in range(nb)]
                           for i in range(dim)]))
    for W, b in zip(net.weights[:-1], net.biases[:-1]):
        Wm = _mat(W.tolist())
        Z = _add_bias(Wm * H, b)
        H = _elementwise(Z, lambda z: z.tanh())
        if with_grad:
            S = _elementwise(Z, _dtanh)
            J = [_elementwise2(S, Wm * Jd, lambda s, j: s * j) for Jd in J]
    Wo = _mat(net.weights[-1].tolist())
    V = _add_bias(Wo * H, net.biases[-1])
    V = [V[0, j] for j in range(nb)]
    if not with_grad:
        return V, None
    G = [[(Wo * Jd)[0, j] for j in range(nb)] for Jd in J]
    return V, G


def _enclosures(net, lo, hi):
    """Arb enclosures on each box: the state balls ``X`` (per coordinate, per box), the
    natural form ``V_nat`` of ``net``, its gradient ``G`` and the mean-value form ``V_mv``."""
    import flint

    arb = flint.arb
    nb = len(lo)
    mid = 0.5 * (lo + hi)
    rad = np.maximum(hi - mid, mid - lo)
    X = [[arb(float(mid[j, d]), float(rad[j, d]) * (1 + 2.0 ** -50)) for j in range(nb)]
         for d in range(2)]
    V_nat, G = _forward(net, X, with_grad=True)
    Vm, _ = _forward(net, [[arb(float(mid[j, d])) for j in range(nb)] for d in range(2)], False)
    V_mv = []
    for j in range(nb):
        dx = [arb(0, float(rad[j, d]) * (1 + 2.0 ** -50)) for d in range(2)]
        V_mv.append(Vm[j] + G[0][j] * dx[0] + G[1][j] * dx[1])
    return X, V_nat, G, V_mv


def _check_batch(net, fld, region, lo, hi, c0, c, touches, faces=None):
    import flint

    arb = flint.arb
    nb = len(lo)
    X, V_nat, G, V_mvs = _enclosures(net, lo, hi)
    P, r = region.P, arb(region.r)
    center = None if region.center is None else [
        arb(float(region.center[0][i])).union(arb(float(region.center[1][i]))) for i in range(2)]
    ok = np.zeros(nb, bool)
    for j in range(nb):
        V_mv = V_mvs[j]
        V_lo = max(float(V_nat[j].lower()), float(V_mv.lower()))
        V_hi = min(float(V_nat[j].upper()), float(V_mv.upper()))
        x1, x2 = X[0][j], X[1][j]
        f1, f2 = fld.arb_f([x1, x2])
        D_hi = float((G[0][j] * f1 + G[1][j] * f2).upper())
        in_omega = True
        for a in (lo[j, 0], hi[j, 0]):
            for b in (lo[j, 1], hi[j, 1]):
                a_, b_ = arb(float(a)), arb(float(b))
                if center is not None:
                    a_, b_ = a_ - center[0], b_ - center[1]
                q = P[0, 0] * a_ * a_ + 2 * P[0, 1] * a_ * b_ + P[1, 1] * b_ * b_
                in_omega &= bool(q.upper() <= r.lower())
        c0_ok = in_omega or V_lo > c0
        above = V_lo > c
        if touches[j] and faces is not None:  # V > c, or closed and the flow enters R
            f = (f1, f2)
            enters = all(bool(f[d] > 0) for d in range(2) if faces[0][j, d]) and all(
                bool(f[d] < 0) for d in range(2) if faces[1][j, d])
            ok[j] = c0_ok and (above or (enters and (D_hi < 0 or (V_hi < c0 and in_omega))))
        elif touches[j]:
            ok[j] = c0_ok and above
        else:
            ok[j] = c0_ok and (above or D_hi < 0 or (V_hi < c0 and in_omega))
    return ok


def recheck_boxes(net, fld, region, closed, c0: float, c: float, R_lo, R_hi,
                  chunk: int = 2000, max_split: int = 3, inflow: bool = False) -> dict:
    """Arb re-check of all closed boxes: ``{'n_checked', 'n_failed', 'n_split', ...}``.

    ``R_lo, R_hi``: the region box; boxes touching its boundary must have ``V_NN > c``, or with
    ``inflow`` close like the others and have Arb's ``f`` point strictly into the box on each
    face they touch (``f_i > 0`` at ``x_i = R_lo_i``, ``f_i < 0`` at ``x_i = R_hi_i``).

    Arb's balls can be wider than the float intervals (``1 - t^2`` on a ball around 0, say);
    a box that fails is quartered and its children checked, up to ``max_split`` times (the
    closing conditions are pointwise, so proving them on the children proves them on the box).
    """
    lo = np.concatenate([b[0] for b in closed])
    hi = np.concatenate([b[1] for b in closed])

    def check(lo, hi):
        at_lo, at_hi = np.isclose(lo, R_lo), np.isclose(hi, R_hi)
        touches = np.any(at_lo | at_hi, axis=1)
        faces = (at_lo, at_hi) if inflow else None
        return _check_batch(net, fld, region, lo, hi, c0, c, touches, faces)

    return _split_and_check(check, lo, hi, chunk, max_split)


def _split_and_check(check, lo, hi, chunk: int, max_split: int) -> dict:
    """``check(lo, hi) -> ok`` on the boxes in chunks; the failing ones quartered and checked
    again, up to ``max_split`` times. The counts and seconds of :func:`recheck_boxes`."""
    import flint

    from zubov_exp.certify.bounds import quarter

    t0 = time.perf_counter()
    n_checked, n_split = len(lo), 0
    ok = np.ones(len(lo), bool)
    for depth in range(max_split + 1):
        ok = np.ones(len(lo), bool)
        for s in range(0, len(lo), chunk):
            ok[s:s + chunk] = check(lo[s:s + chunk], hi[s:s + chunk])
        if ok.all() or depth == max_split:
            break
        n_split += int((~ok).sum())
        lo, hi = quarter(lo[~ok], hi[~ok])
        n_checked += len(lo)
    return {"n_checked": int(n_checked), "n_failed": int((~ok).sum()), "n_split": n_split,
            "seconds": time.perf_counter() - t0, "backend": f"python-flint {flint.__version__}"}


def _check_logit_batch(net, lo, hi, L: float):
    """Whether the Arb enclosure (natural or mean-value form) of ``net`` is above ``L``."""
    import flint

    _, V_nat, _, V_mv = _enclosures(net, lo, hi)
    L_ = flint.arb(float(L))
    # arb comparisons are True only when certain: the whole ball lies above L
    return np.array([bool(a > L_) or bool(b > L_) for a, b in zip(V_nat, V_mv)], dtype=bool)


def recheck_logit_boxes(net, closed, L: float, chunk: int = 2000, max_split: int = 3) -> dict:
    """Arb re-check that ``net`` (a classifier's logits) exceeds ``L`` on every box of
    ``closed = (lo, hi)``; a failing box is quartered up to ``max_split`` times, as in
    :func:`recheck_boxes`. Returns ``{'n_checked', 'n_failed', 'n_split', ...}``."""
    lo, hi = closed
    return _split_and_check(lambda a, b: _check_logit_batch(net, a, b, L), lo, hi, chunk,
                            max_split)
