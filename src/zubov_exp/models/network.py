"""The network ``V_NN`` of Algorithm 2: a plain MLP with a fixed input normalisation.

``ZubovNet`` maps a batch of states ``(N, dim)`` to ``(N,)``:

1. feature map (``input: state`` = identity; ``input: angle_diff`` = angles minus the last
   angle, which is dropped),
2. affine normalisation of the features to ``[-1, 1]`` over the region box (float64
   buffers, saved in the ``state_dict``; the big offsets of a power system, such as
   ``omega ~ 120 pi``, are removed before any float32 arithmetic),
3. ``depth`` hidden layers of ``width`` neurons (optionally residual),
4. a linear output neuron, optionally squashed (``sigmoid``) or clipped (``clamp``).

The output is float64 whatever the weights' dtype.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from zubov_exp.errors import ConfigError
from zubov_exp.models.config import NetworkConfig

#: The activations as the functions ``nn.Tanh``, ``nn.ReLU``, ... call in ``forward`` (with
#: those modules' default arguments), called directly in :meth:`ZubovNet.logits`: a module
#: call costs about as much as a small layer's arithmetic (a V_NN call of ten states made
#: 16 module calls).
_ACTIVATION_FNS = {
    "tanh": torch.tanh,
    "relu": F.relu,
    "silu": F.silu,
    "gelu": F.gelu,
    "softplus": F.softplus,
}
_DTYPES = {"float64": torch.float64, "float32": torch.float32}


def feature_box(
    low: np.ndarray, high: np.ndarray, angle_indices: Sequence[int] | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The feature map's index arrays and the box its features fill.

    Parameters
    ----------
    low, high : (dim,) arrays
        The region box.
    angle_indices : sequence of int or None
        State indices of the angles; the last one is the reference (dropped). ``None`` means
        the identity map.

    Returns
    -------
    keep : (F,) int array
        State index behind each feature.
    is_angle : (F,) bool array
        Features from which the reference angle is subtracted.
    feat_low, feat_high : (F,) float arrays
        Feature box: ``[low_i - high_ref, high_i - low_ref]`` for an angle difference, the
        state's own bounds otherwise.
    """
    low = np.asarray(low, dtype=np.float64).reshape(-1)
    high = np.asarray(high, dtype=np.float64).reshape(-1)
    dim = low.size
    if angle_indices is None:
        return np.arange(dim), np.zeros(dim, dtype=bool), low.copy(), high.copy()
    idx = [int(i) for i in angle_indices]
    bad = [i for i in idx if not 0 <= i < dim]
    if bad:
        raise ValueError(
            f"network.angle_indices {idx} has entries {bad} outside the state indices "
            f"0..{dim - 1}"
        )
    ref = idx[-1]
    keep = np.array([i for i in range(dim) if i != ref])
    is_angle = np.isin(keep, idx)
    feat_low = np.where(is_angle, low[keep] - high[ref], low[keep])
    feat_high = np.where(is_angle, high[keep] - low[ref], high[keep])
    return keep, is_angle, feat_low, feat_high


class ZubovNet(nn.Module):
    """MLP approximation of the Zubov function ``V(x) = tanh(alpha I(x))``.

    Parameters
    ----------
    dim : int
        State dimension.
    cfg : NetworkConfig
        Architecture.
    low, high : (dim,) array_like
        Region box used for the input normalisation (e.g. ``system.region.low/high``).
    """

    def __init__(self, dim: int, cfg: NetworkConfig, low, high):
        super().__init__()
        low = np.asarray(low, dtype=np.float64).reshape(-1)
        high = np.asarray(high, dtype=np.float64).reshape(-1)
        if low.size != dim or high.size != dim:
            raise ValueError(
                f"ZubovNet: region low/high must have {dim} entries (the state dimension), "
                f"got {low.size} and {high.size}"
            )
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high)) and np.all(low < high)):
            raise ValueError(
                f"ZubovNet: region needs finite low < high, got low={low}, high={high}")
        self.dim = int(dim)
        self.cfg = cfg
        angles = cfg.angle_indices if cfg.needs_angles() else None
        if cfg.needs_angles() and angles is None:
            raise ConfigError(
                f"network.input={cfg.input!r} needs network.angle_indices (the state indices of "
                "the angles; the app takes them from the system), got None")
        keep, is_angle, flo, fhi = feature_box(low, high, angles)
        self.trig = cfg.input == "angle_trig"
        # angle_trig: each angle difference d becomes (sin d, cos d), so V_NN is 2 pi periodic
        # in every angle, as V is (f and W are), and invariant to the common angle shift
        self.in_features = int(keep.size + (is_angle.sum() if self.trig else 0))
        self.ref_index = int(angles[-1]) if angles is not None else -1
        self.register_buffer("keep", torch.as_tensor(keep, dtype=torch.long), persistent=False)
        self.register_buffer("is_angle", torch.as_tensor(is_angle), persistent=False)
        # the trig features as plain gathers (the same values as the boolean masks, without a
        # nonzero() per call): state index of each non-reference angle, feature position of
        # each non-angle feature
        self.register_buffer("angle_states", torch.as_tensor(keep[is_angle], dtype=torch.long),
                             persistent=False)
        self.register_buffer("plain_features", torch.as_tensor(np.flatnonzero(~is_angle),
                                                               dtype=torch.long), persistent=False)
        self.register_buffer("plain_states", torch.as_tensor(keep[~is_angle], dtype=torch.long),
                             persistent=False)  # state index of each non-angle feature
        self.register_buffer("center", torch.as_tensor(0.5 * (flo + fhi), dtype=torch.float64))
        self.register_buffer("halfwidth", torch.as_tensor(0.5 * (fhi - flo), dtype=torch.float64))

        dtype = _DTYPES[cfg.dtype]
        self.hidden = nn.ModuleList(
            [nn.Linear(self.in_features if k == 0 else cfg.width, cfg.width, dtype=dtype)
             for k in range(cfg.depth)]
        )
        self._act_fn = _ACTIVATION_FNS[cfg.activation]
        self.out = nn.Linear(cfg.width, 1, dtype=dtype)
        self.reset_parameters()

    def reset_parameters(self) -> None:
        """Glorot-uniform weights, zero biases (TensorFlow's default, the paper's platform)."""
        gain = nn.init.calculate_gain(self.cfg.activation) if self.cfg.activation in (
            "tanh", "relu") else 1.0
        for layer in self.hidden:
            nn.init.xavier_uniform_(layer.weight, gain=gain)
            nn.init.zeros_(layer.bias)
        nn.init.xavier_uniform_(self.out.weight)
        nn.init.zeros_(self.out.bias)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """Feature map and normalisation: ``(N, dim) -> (N, in_features)``, in float64.

        Column gathers are ``index_select`` (a third of advanced indexing's cost on a small
        batch, the same values). ``angle_trig`` normalises only the plain features (the
        normalised angle differences would be dropped for their sine and cosine): the same
        element-wise operations on the same elements, so the same bits.
        """
        x = x.to(self.center.dtype)
        if self.trig:
            ref = x[:, self.ref_index : self.ref_index + 1]
            d = torch.index_select(x, 1, self.angle_states) - ref
            cols = self.plain_features
            zp = ((torch.index_select(x, 1, self.plain_states)
                   - torch.index_select(self.center, 0, cols))
                  / torch.index_select(self.halfwidth, 0, cols))
            return torch.cat([zp, torch.sin(d), torch.cos(d)], dim=1)
        z = torch.index_select(x, 1, self.keep)
        if self.ref_index >= 0:
            z = z - torch.where(self.is_angle, x[:, self.ref_index : self.ref_index + 1], 0.0)
        return (z - self.center) / self.halfwidth

    def same_features(self, other: "ZubovNet") -> bool:
        """Whether ``other.features`` is this net's feature map (same input kind, indices and
        normalisation box, on the same device): a composite computes it once for both."""
        mine, theirs = (self.keep, self.is_angle, self.center, self.halfwidth), (
            other.keep, other.is_angle, other.center, other.halfwidth)
        return (self.dim == other.dim and self.trig == other.trig
                and self.ref_index == other.ref_index
                and all(a.device == b.device and a.dtype == b.dtype and a.shape == b.shape
                        and torch.equal(a, b) for a, b in zip(mine, theirs)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``V_NN`` on a batch: ``(N, dim) -> (N,)`` float64."""
        if x.ndim != 2 or x.shape[1] != self.dim:
            raise ValueError(
                f"ZubovNet expects input of shape (N, {self.dim}), got {tuple(x.shape)}")
        return self.head(self.features(x))

    def head(self, z: torch.Tensor) -> torch.Tensor:
        """The layers after the feature map: ``(N, in_features)`` float64 -> ``(N,)`` float64,
        ``squash(logits(z))``."""
        return self.squash(self.logits(z))

    def logits(self, z: torch.Tensor) -> torch.Tensor:
        """The hidden layers and the output neuron before ``cfg.output``: ``(N, in_features)``
        float64 -> ``(N,)`` float64 (cast to the weights' dtype before the first layer, back
        to float64 after the last)."""
        h = z.to(self.out.weight.dtype)
        act, residual = self._act_fn, self.cfg.residual
        for k, layer in enumerate(self.hidden):  # = nn.Tanh()(layer(h)) etc., bit for bit
            a = act(F.linear(h, layer.weight, layer.bias))
            h = h + a if (residual and k > 0) else a
        return F.linear(h, self.out.weight, self.out.bias).squeeze(-1).to(z.dtype)

    def squash(self, v: torch.Tensor) -> torch.Tensor:
        """``cfg.output`` applied to the output neuron's raw values (``linear``: unchanged)."""
        if self.cfg.output == "sigmoid":
            v = torch.sigmoid(v)
        elif self.cfg.output == "clamp":
            # straight-through: the value is clipped, the gradient is that of the raw output
            v = v + (v.clamp(0.0, 1.0) - v).detach()
        return v


def count_parameters(module: nn.Module, trainable_only: bool = True) -> int:
    """Number of (trainable) parameters of ``module``; buffers are not counted."""
    return int(sum(p.numel() for p in module.parameters() if p.requires_grad or not trainable_only))
