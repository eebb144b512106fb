"""Sound enclosures of a tanh network ``V_NN``, its gradient and ``grad V_NN . f`` on boxes.

For a batch of boxes ``[lo, hi]`` (shape ``(B, dim)``), interval forward mode carries each
layer's value and its Jacobian with respect to the input (both as intervals) through the
network. The value is enclosed twice and the two enclosures intersected: the natural interval
extension, and the mean-value form ``V(m) + G(box) . (box - m)`` (``m`` the box centre,
``G`` the gradient enclosure), which is the tighter one on small boxes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zubov_exp.certify import interval as ia


@dataclass(frozen=True)
class TanhMLP:
    """The affine layers of a ``ZubovNet`` with ``input: state``, tanh and a linear output.

    ``x -> (x - center) / halfwidth -> tanh(W_k h + b_k) ... -> w_out h + b_out``.
    """

    center: np.ndarray
    halfwidth: np.ndarray
    weights: tuple
    biases: tuple

    @property
    def dim(self) -> int:
        return int(self.center.size)

    @classmethod
    def from_model(cls, model) -> "TanhMLP":
        net = getattr(model, "net", None)
        if net is None:
            raise ValueError(
                f"formal certificates need a single-network ZubovModel, got {type(model).__name__}"
                " (a classifier + regressor composite is discontinuous at its threshold)")
        return cls.from_net(net)

    @classmethod
    def logits_of(cls, model) -> "TanhMLP":
        """The pre-sigmoid network of a classifier (``output: sigmoid``): ``p = sigmoid(.)``.

        The returned network's :meth:`value` / :meth:`enclose` are the logits; a ``linear``
        output is accepted too (then the logits are the output)."""
        net = getattr(model, "net", None)
        if net is None:
            raise ValueError(f"a classifier must be a single-network ZubovModel, "
                             f"got {type(model).__name__}")
        return cls.from_net(net, outputs=("sigmoid", "linear"))

    @classmethod
    def from_net(cls, net, outputs=("linear", "clamp")) -> "TanhMLP":
        """The affine layers of ``net`` (a ``ZubovNet``); ``outputs``: the output kinds accepted
        (the squash is dropped: the layers compute the output neuron's raw value)."""
        cfg = net.cfg
        bad = {k: v for k, v in (("activation", cfg.activation), ("input", cfg.input),
                                 ("residual", cfg.residual), ("output", cfg.output))
               if v != {"activation": "tanh", "input": "state", "residual": False,
                        "output": "linear"}[k] and not (k == "output" and v in outputs)}
        if bad:
            out = ("linear (or clamp)" if tuple(outputs) == ("linear", "clamp")
                   else " or ".join(outputs))
            raise ValueError(f"formal certificates support tanh networks on the raw state with a "
                             f"{out} output, no residual layers; this one has {bad}")
        get = lambda t: t.detach().cpu().double().numpy().copy()  # noqa: E731
        layers = list(net.hidden) + [net.out]
        return cls(get(net.center), get(net.halfwidth), tuple(get(l.weight) for l in layers),
                   tuple(get(l.bias) for l in layers))

    def value(self, x: np.ndarray) -> np.ndarray:
        """Plain float64 evaluation (no enclosure), for grids and tests."""
        h = (x - self.center) / self.halfwidth
        for W, b in zip(self.weights[:-1], self.biases[:-1]):
            h = np.tanh(h @ W.T + b)
        return h @ self.weights[-1][0] + self.biases[-1][0]

    def enclose(self, lo: np.ndarray, hi: np.ndarray):
        """Enclosures of ``V``, ``grad V`` on the boxes ``[lo, hi]`` (B, dim).

        Returns ``(V_lo, V_hi)`` of shape (B,) and ``(G_lo, G_hi)`` of shape (B, dim).
        """
        V_nat, G = self._forward((lo, hi), with_grad=True)
        return self._with_mean_value(lo, hi, V_nat, G), G

    def _with_mean_value(self, lo, hi, V, G):
        """``V`` intersected with the mean-value form ``V(m) + G . (box - m)`` (m the box
        centres), which is tighter on small boxes."""
        m = 0.5 * (lo + hi)
        Vm, _ = self._forward((m, m.copy()), with_grad=False)
        d = (ia.down(lo - m), ia.up(hi - m))  # box - m, covering the rounding of lo - m
        V_mv = Vm
        for i in range(lo.shape[1]):
            V_mv = ia.add(V_mv, ia.mul((G[0][:, i], G[1][:, i]), (d[0][:, i], d[1][:, i])))
        return (np.maximum(V[0], V_mv[0]), np.minimum(V[1], V_mv[1]))

    def enclose_affine(self, lo: np.ndarray, hi: np.ndarray, forms: bool = False):
        """Tighter enclosures of ``V``, ``grad V`` (same returns as :meth:`enclose`; with
        ``forms`` also the gradient's affine forms, see :func:`lie_derivative_affine`).

        Each layer's values are carried as affine forms in the box's normalised coordinates
        ``e in [-1, 1]^dim``: ``h = c + A e + [-r, r]`` (``c`` (B, n), ``A`` (B, n, dim), ``r``
        (B, n) >= 0), so the dependence on the input is not lost from layer to layer as in the
        natural interval extension (whose widths grow with ``|W|`` row sums, ~10x a layer on
        a trained 64-wide net). Affine layers are exact on the forms; every float64 product
        and sum is enclosed by :func:`interval.matvec` and its excess moved into ``r``.
        ``tanh`` on ``z = c + A e +- r`` (range ``[l, u]``) is linearised at ``c``:
        ``tanh(z) = tanh(c) + lam (z - c) + g``, ``lam`` the midpoint of the enclosure
        ``[d_lo, d_hi]`` of ``tanh'`` on ``[l, u]``; by the mean value theorem
        ``|g| <= (d_hi - d_lo) / 2 * max|z - c|``. The Jacobian is the interval forward mode
        of :meth:`enclose` with ``tanh'`` enclosed on the (much tighter) ranges ``[l, u]``.
        The value is intersected with the mean-value form, as in :meth:`enclose`.
        """
        B, dim = lo.shape
        c, A, r = self._affine_input(lo, hi)
        # the Jacobian d h / d u (u the normalised input) as affine forms too, one column per
        # input: Jc (B, n, dim), JA (B, n, dim, dim) (last axis: the symbols e), Jr (B, n, dim)
        Jc = np.broadcast_to(np.eye(dim), (B, dim, dim)).copy()
        JA = np.zeros((B, dim, dim, dim))
        Jr = np.zeros((B, dim, dim))
        for W, b in zip(self.weights[:-1], self.biases[:-1]):
            (c, A, r), (Jc, JA, Jr) = _tanh_layer_affine(W, b, c, A, r, Jc, JA, Jr)
        c, A, r = _affine(self.weights[-1], self.biases[-1], c, A, r)
        s, v = _span(c, A, r)
        v = (v[0][:, 0], v[1][:, 0])
        gc, gA, gr = _jac_affine(self.weights[-1], Jc, JA, Jr)  # (B, 1, dim), ...
        gs = _inflate(np.abs(gA).sum(3) + gr)[:, 0, :]
        Gu = (ia.down(gc[:, 0, :] - gs), ia.up(gc[:, 0, :] + gs))
        inv = (ia.down(1.0 / self.halfwidth), ia.up(1.0 / self.halfwidth))
        G = ia.mul(Gu, (np.broadcast_to(inv[0], Gu[0].shape), np.broadcast_to(inv[1], Gu[0].shape)))
        if not forms:
            return self._with_mean_value(lo, hi, v, G), G
        # d V / d u_j = gc_j + gA_j . e +- gr_j for x = m + rad * e (e in [-1, 1]^dim), the
        # centre m and half-widths rad of :meth:`_affine_input`; d V / d x_j = (1 / hw_j) d V / d u_j
        m = 0.5 * (lo + hi)
        rad = ia.up(np.maximum(ia.up(hi - m), ia.up(m - lo)))
        grad_form = AffineGradient(m, rad, gc[:, 0, :], gA[:, 0, :, :], gr[:, 0, :], inv)
        return self._with_mean_value(lo, hi, v, G), G, grad_form

    def _affine_input(self, lo: np.ndarray, hi: np.ndarray):
        """The normalised input ``(x - center) / halfwidth`` on the boxes as affine forms
        ``c + A e + [-r, r]`` (``A`` diagonal), every rounding in ``r``."""
        B, dim = lo.shape
        m = 0.5 * (lo + hi)
        rad = ia.up(np.maximum(ia.up(hi - m), ia.up(m - lo)))  # box = m + rad * e
        cz = ia.sub(ia.point(m), ia.point(self.center))
        cz = (ia.down(np.minimum(cz[0] / self.halfwidth, cz[1] / self.halfwidth)),
              ia.up(np.maximum(cz[0] / self.halfwidth, cz[1] / self.halfwidth)))
        c = 0.5 * (cz[0] + cz[1])
        r = ia.up(np.maximum(ia.up(cz[1] - c), ia.up(c - cz[0])))
        a_hi = ia.up(rad / self.halfwidth)  # the diagonal of A, rounded up
        A = np.zeros((B, dim, dim))
        for i in range(dim):
            A[:, i, i] = rad[:, i] / self.halfwidth[i]
        r = ia.up(r + ia.up(a_hi - np.diagonal(A, axis1=1, axis2=2)))  # A's rounding
        return c, A, r

    def _forward(self, box, with_grad: bool):
        dim = box[0].shape[1]
        # (x - center) / halfwidth: subtraction then division, each rounded outward
        h = ia.sub(box, ia.point(self.center))
        h = (ia.down(np.minimum(h[0] / self.halfwidth, h[1] / self.halfwidth)),
             ia.up(np.maximum(h[0] / self.halfwidth, h[1] / self.halfwidth)))
        J = None
        if with_grad:
            # d h_i / d x_j = delta_ij / halfwidth_i; the division rounds, so one ulp each way
            inv = 1.0 / self.halfwidth
            n = box[0].shape[0]
            J = (np.broadcast_to(np.diag(ia.down(inv)), (n, dim, dim)),
                 np.broadcast_to(np.diag(ia.up(inv)), (n, dim, dim)))
        for W, b in zip(self.weights[:-1], self.biases[:-1]):
            z = ia.matvec(W, h, b)
            h = ia.tanh(z)
            if with_grad:
                Jz = ia.matmul_cols(W, J)
                d = ia.dtanh(z, h)
                J = ia.mul((d[0][..., None], d[1][..., None]), Jz)
        v = ia.matvec(self.weights[-1], h, self.biases[-1])
        v = (v[0][:, 0], v[1][:, 0])
        if not with_grad:
            return v, None
        G = ia.matmul_cols(self.weights[-1], J)
        return v, (G[0][:, 0, :], G[1][:, 0, :])


INFLATE = 1.0 + 2.0 ** -40  # covers the round-off of <= 500 float ops on nonnegative terms


def _inflate(x):
    """An upper bound on the exact value of a nonnegative expression ``x`` computed in float64
    with at most a few hundred ``+``, ``*`` of nonnegative terms in round-to-nearest (each op
    loses at most a factor ``1 - u``): ``x (1 + 2^-40) + TINY``."""
    return x * INFLATE + ia.TINY


def _point_matvec(W, a, b=None):
    """``y = W a (+ b)`` in float64 over the axis -2 of ``a`` (``(B, k)`` or ``(B, k, p)``),
    and a bound ``err >= |y - exact|`` (Higham eq. 3.5: ``gamma_k |W| |a|``, plus the bias
    addition's ``u |y|``)."""
    k = W.shape[1]
    x = a if a.ndim == 2 else np.swapaxes(a, 1, 2)
    shape = x.shape
    x2 = x.reshape(-1, k)
    y = x2 @ W.T
    err = ia._gamma(k) * _inflate(np.abs(x2) @ np.abs(W).T)
    if b is not None:
        y = y + b
        err = err + np.abs(y) * 2.0 ** -52
    y, err = y.reshape(shape[:-1] + (-1,)), _inflate(err).reshape(shape[:-1] + (-1,))
    if a.ndim == 3:
        y, err = np.swapaxes(y, 1, 2), np.swapaxes(err, 1, 2)
    return y, err


def _nonneg_matvec(W_abs, r):
    """An upper bound on ``|W| r`` for ``r >= 0`` of shape ``(B, k)``."""
    return _inflate(r @ W_abs.T)


def lie_derivative(G, F):
    """Enclosure of ``G . F`` for interval gradients ``G`` and vector fields ``F`` (B, dim)."""
    out = ia.mul((G[0][:, 0], G[1][:, 0]), (F[0][:, 0], F[1][:, 0]))
    for i in range(1, G[0].shape[1]):
        out = ia.add(out, ia.mul((G[0][:, i], G[1][:, i]), (F[0][:, i], F[1][:, i])))
    return out


@dataclass(frozen=True)
class AffineGradient:
    """The gradient of ``V_NN`` on boxes as affine forms (:meth:`TanhMLP.enclose_affine`):
    for every ``e in [-1, 1]^dim`` and ``x = m + rad * e``, ``d V / d x_j`` lies in
    ``inv_j * (c_j + A_j . e + [-r_j, r_j])`` (``inv`` an enclosure of ``1 / halfwidth``).
    Shapes: ``m``, ``rad``, ``c``, ``r`` (B, dim); ``A`` (B, dim, dim) (last axis: ``e``)."""

    m: np.ndarray
    rad: np.ndarray
    c: np.ndarray
    A: np.ndarray
    r: np.ndarray
    inv: tuple


def _mag(a):
    """``max |x|`` over the interval ``a``."""
    return np.maximum(np.abs(a[0]), np.abs(a[1]))


def lie_derivative_affine(g: AffineGradient, F_m, J):
    """Enclosure of ``grad V_NN . f`` on the boxes of ``g`` that keeps the correlation between
    ``grad V_NN`` and ``f`` across the box (the interval product :func:`lie_derivative` loses
    it: where ``|grad V| |f|`` is much larger than ``|grad V . f|``, as near a DOA's boundary,
    it is far wider).

    ``F_m``: an enclosure ``(lo, hi)`` (B, dim) of ``f(m)``; ``J``: an enclosure (B, dim, dim) of
    the Jacobian ``d f_i / d x_k`` on the boxes ``[m - rad, m + rad]``. By the mean value theorem
    ``f_i(x) = f_i(m) + sum_k l_ik e_k`` with ``l_ik in J_ik rad_k``. Each factor is a form
    ``C + L . e + rho`` with interval coefficients (``|rho| <= R``) valid at every ``e``;
    their product is ``C1 C2 + (C1 L2 + C2 L1) . e`` plus a remainder at most
    ``|L1|_1 |L2|_1 + R1 (|C2| + |L2|_1) + R2 (|C1| + |L1|_1) + R1 R2``; over the box the sum
    lies in ``C + sum_k |L_k| [-1, 1] + [-R, R]``. Every coefficient is an outward-rounded
    interval, every remainder rounded up. Returns ``(D_lo, D_hi)`` (B,).
    """
    B, dim = g.c.shape
    C = (np.zeros(B), np.zeros(B))
    L = [(np.zeros(B), np.zeros(B)) for _ in range(dim)]
    R = np.zeros(B)
    for i in range(dim):
        s = (np.full(B, g.inv[0][i]), np.full(B, g.inv[1][i]))
        C1 = ia.mul(s, ia.point(g.c[:, i]))
        L1 = [ia.mul(s, ia.point(g.A[:, i, k])) for k in range(dim)]
        R1 = ia.up(_mag(s) * g.r[:, i])
        C2 = (F_m[0][:, i], F_m[1][:, i])
        L2 = [ia.mul((J[0][:, i, k], J[1][:, i, k]), ia.point(g.rad[:, k])) for k in range(dim)]
        R2 = np.zeros(B)
        C = ia.add(C, ia.mul(C1, C2))
        for k in range(dim):
            L[k] = ia.add(L[k], ia.add(ia.mul(C1, L2[k]), ia.mul(C2, L1[k])))
        l1 = _inflate(sum(_mag(a) for a in L1))
        l2 = _inflate(sum(_mag(a) for a in L2))
        R = _inflate(R + l1 * l2 + R1 * (_mag(C2) + l2) + R2 * (_mag(C1) + l1) + R1 * R2)
    span = _inflate(sum(_mag(a) for a in L) + R)
    return ia.down(C[0] - span), ia.up(C[1] + span)


def quarter(lo, hi):
    """Each box split into its four quadrants (2-D)."""
    m = 0.5 * (lo + hi)
    out_lo, out_hi = [], []
    for sx in (0, 1):
        for sy in (0, 1):
            l = np.stack([np.where(sx, m[:, 0], lo[:, 0]), np.where(sy, m[:, 1], lo[:, 1])], 1)
            h = np.stack([np.where(sx, hi[:, 0], m[:, 0]), np.where(sy, hi[:, 1], m[:, 1])], 1)
            out_lo.append(l)
            out_hi.append(h)
    return np.concatenate(out_lo), np.concatenate(out_hi)


def _affine(W, b, c, A, r):
    """``W h + b`` on the form ``h = c + A e +- r``: exact in the reals; the float products'
    errors (Higham's a priori bound) go into the radius."""
    c2, e1 = _point_matvec(W, c, b)
    A2, e2 = _point_matvec(W, A)  # A (B, n, dim) on its axis 1
    Wr = _nonneg_matvec(np.abs(W), r)
    return c2, A2, _inflate(e1 + e2.sum(2) + Wr)


def _span(c, A, r):
    """``s >= |A e| + r`` and the interval ``c +- s`` of the form."""
    s = _inflate(np.abs(A).sum(2) + r)  # |A e| + r <= s
    return s, (ia.down(c - s), ia.up(c + s))


def _jac_affine(W, Jc, JA, Jr):
    """:func:`_affine` (no bias) on each Jacobian column's form."""
    out = [_affine(W, None, Jc[:, :, j], JA[:, :, j, :], Jr[:, :, j]) for j in range(Jc.shape[2])]
    return (np.stack([o[0] for o in out], 2), np.stack([o[1] for o in out], 2),
            np.stack([o[2] for o in out], 2))


def _tanh_layer_affine(W, b, c, A, r, Jc, JA, Jr):
    """One hidden layer ``tanh(W h + b)`` on the value's and the Jacobian's affine forms (see
    :meth:`TanhMLP.enclose_affine`); returns both new forms."""
    c, A, r = _affine(W, b, c, A, r)
    s, z = _span(c, A, r)
    t_box = ia.tanh(z)
    d = ia.dtanh(z, t_box)
    # tanh'(z) = tanh'(c) + mu (z - c) + g2, mu the midpoint of an enclosure of
    # tanh'' = -2 tanh tanh' on [l, u], |g2| <= its half-width * max|z - c|
    dd = ia.scale(-2.0, ia.mul(t_box, d))
    mu = 0.5 * (dd[0] + dd[1])
    T = ia.tanh_point(c)  # tanh(c) enclosed (no libm)
    sc = ia.dtanh((c, c), T)
    dc = 0.5 * (sc[0] + sc[1])
    dA = mu[..., None] * A
    dr = _inflate(np.maximum(ia.up(sc[1] - dc), ia.up(dc - sc[0]))
                  + np.abs(mu) * r + ia.up(dd[1] - dd[0]) * 0.5 * s
                  + (np.abs(dA) * 2.0 ** -52).sum(2))
    # Jh = d * Jz, entrywise (d broadcast over the Jacobian's columns)
    jc, jA, jr = _jac_affine(W, Jc, JA, Jr)
    dc_, dA_, dr_ = dc[:, :, None], dA[:, :, None, :], dr[:, :, None]
    nc = dc_ * jc
    p1, p2 = dc_[..., None] * jA, jc[..., None] * dA_
    nA = p1 + p2
    a1, j1 = np.abs(dA_).sum(3), np.abs(jA).sum(3)  # |dA|_1, |jA|_1
    Jr = _inflate(a1 * j1  # the quadratic term (dA e)(jA e)
                  + dr_ * (np.abs(jc) + j1 + jr) + (np.abs(dc_) + a1) * jr
                  + np.abs(nc) * 2.0 ** -52
                  + ((np.abs(p1) + np.abs(p2)) * 2.0 ** -51).sum(3))
    # the value: tanh linearised at c, tanh(z) = tanh(c) + lam (z - c) + g
    lam = 0.5 * (d[0] + d[1])
    t = 0.5 * (T[0] + T[1])
    t_err = ia.up(np.maximum(ia.up(T[1] - t), ia.up(t - T[0])))  # |t - tanh(c)|
    lamA = lam[..., None] * A
    r = _inflate(lam * r + ia.up(d[1] - d[0]) * 0.5 * s + t_err
                 + (np.abs(lamA) * 2.0 ** -52).sum(2))
    return (t, lamA, r), (nc, nA, Jr)
