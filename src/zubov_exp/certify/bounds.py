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
        m = 0.5 * (lo + hi)
        Vm, _ = self._forward((m, m.copy()), with_grad=False)
        d = (ia.down(lo - m), ia.up(hi - m))  # box - m, covering the rounding of lo - m
        V_mv = Vm
        for i in range(lo.shape[1]):
            V_mv = ia.add(V_mv, ia.mul((G[0][:, i], G[1][:, i]), (d[0][:, i], d[1][:, i])))
        V = (np.maximum(V_nat[0], V_mv[0]), np.minimum(V_nat[1], V_mv[1]))
        return V, G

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


def lie_derivative(G, F):
    """Enclosure of ``G . F`` for interval gradients ``G`` and vector fields ``F`` (B, dim)."""
    out = ia.mul((G[0][:, 0], G[1][:, 0]), (F[0][:, 0], F[1][:, 0]))
    for i in range(1, G[0].shape[1]):
        out = ia.add(out, ia.mul((G[0][:, i], G[1][:, i]), (F[0][:, i], F[1][:, i])))
    return out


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
