"""Lightning wrappers of Algorithm 2: the regression module and the data module.

The loss is the paper's mean-squared error between ``V_NN`` and the labels of Algorithm 1,
plus an optional Zubov-PDE residual term. Zubov's equation for ``V = tanh(alpha I)`` reads
``grad V(x) . f(x) = -alpha W(x) (1 - V(x)^2)`` inside the DOA, so on the points with label
``V < 1`` we may penalise

    r(x) = grad V_NN(x) . f(x) + alpha W(x) (1 - V_NN(x)^2).
"""

from __future__ import annotations

import math
from typing import Callable, Optional

import lightning.pytorch as pl
import numpy as np
import torch
from torch.utils.data import BatchSampler, DataLoader, RandomSampler, SequentialSampler, TensorDataset

from zubov_exp.models.config import TrainerConfig
from zubov_exp.models.network import ZubovNet

FandW = Callable[[torch.Tensor], tuple[torch.Tensor, torch.Tensor]]


def check_dataset(data: dict, dim: int, what: str = "data") -> tuple[np.ndarray, np.ndarray]:
    """Validate a data set ``{"x": (N, dim), "V": (N,), "kind": (N,)}``; return ``(x, V)``.

    Raises ``ValueError`` naming the missing key, the bad shape or the first bad value.
    """
    if not isinstance(data, dict) or "x" not in data or "V" not in data:
        keys = sorted(data) if isinstance(data, dict) else type(data).__name__
        raise ValueError(f"{what} must be a dict with keys 'x' and 'V' (and 'kind'), got {keys}")
    x = np.asarray(data["x"], dtype=np.float64)
    v = np.asarray(data["V"], dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != dim:
        raise ValueError(f"{what}['x'] must have shape (N, {dim}), got {x.shape}")
    if v.shape != (x.shape[0],):
        raise ValueError(f"{what}['V'] must have shape ({x.shape[0]},) like x, got {v.shape}")
    if x.shape[0] == 0:
        raise ValueError(f"{what} is empty (0 rows)")
    if not np.all(np.isfinite(x)):
        i, j = map(int, np.argwhere(~np.isfinite(x))[0])
        raise ValueError(f"{what}['x'] must be finite; row {i}, column {j} is {x[i, j]}")
    bad = ~(np.isfinite(v) & (v >= 0) & (v <= 1))
    if bad.any():
        i = int(np.nonzero(bad)[0][0])
        raise ValueError(
            f"{what}['V'] must lie in [0, 1]; row {i} is {v[i]} ({int(bad.sum())} bad rows)")
    return x, v


def zubov_residual(
    value: Callable[[torch.Tensor], torch.Tensor],
    x: torch.Tensor,
    f_and_W: FandW,
    alpha: float,
    create_graph: bool = True,
) -> torch.Tensor:
    """Zubov-PDE residual ``grad V . f + alpha W (1 - V^2)`` of ``value`` at ``x``.

    Parameters
    ----------
    value : callable
        ``(N, dim) -> (N,)`` differentiable torch function (the network, or an exact ``V``).
    x : (N, dim) tensor
        Points (float64); a detached copy with ``requires_grad`` is differentiated.
    f_and_W : callable
        ``x -> (f(x) (N, dim), W(x) (N,))``, e.g. ``system.f_and_W``; not differentiated.
    alpha : float
        Scale of ``V = tanh(alpha I)``.
    create_graph : bool
        Keep the graph so that the residual can be back-propagated to the weights.

    Returns
    -------
    (N,) tensor
    """
    x = x.detach().requires_grad_(True)
    v = value(x)
    (grad,) = torch.autograd.grad(v.sum(), x, create_graph=create_graph)
    with torch.no_grad():
        f, w = f_and_W(x.detach())
    return (grad * f.to(grad.dtype)).sum(-1) + alpha * w.to(v.dtype) * (1.0 - v * v)


class ZubovRegressor(pl.LightningModule):
    """Fits a :class:`ZubovNet` to Algorithm 1's labels.

    Parameters
    ----------
    net : ZubovNet
        The network (its weights are trained in place).
    cfg : TrainerConfig
        Optimiser, schedule, loss and ``pde_weight``.
    f_and_W : callable, optional
        ``x -> (f, W)`` on float64 tensors; required when ``cfg.pde_weight > 0``.
    alpha : float, optional
        Scale of ``V = tanh(alpha I)``; required when ``cfg.pde_weight > 0``.

    The weight of the PDE term in :meth:`total_loss` is the attribute ``pde_weight``:
    ``cfg.pde_weight``, or 0 when ``cfg.pde_finetune_epochs > 0`` (the data loss alone
    first; the fine-tuning phase of :func:`~zubov_exp.models.train.train_model` sets it to
    ``cfg.pde_weight``).

    Logged once per epoch: ``train_loss`` (total), ``train_data`` and ``train_pde`` (with
    the PDE term only), ``val_loss`` (data MSE on the validation set, whatever
    ``cfg.loss``) and ``val_rmse``.
    """

    def __init__(self, net: ZubovNet, cfg: TrainerConfig, f_and_W: Optional[FandW] = None,
                 alpha: Optional[float] = None):
        super().__init__()
        if cfg.pde_weight > 0 and (f_and_W is None or alpha is None):
            raise ValueError(
                f"trainer.pde_weight={cfg.pde_weight} > 0 needs f_and_W and alpha "
                f"(got f_and_W={'set' if f_and_W else None}, alpha={alpha})"
            )
        self.net = net
        self.cfg = cfg
        self.f_and_W = f_and_W
        self.alpha = None if alpha is None else float(alpha)
        self.pde_weight = 0.0 if cfg.pde_finetune_epochs > 0 else float(cfg.pde_weight)
        self._val_sse = 0.0
        self._val_n = 0

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)

    def data_loss(self, pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        err = pred - target
        return (err * err).mean() if self.cfg.loss == "mse" else err.abs().mean()

    def pde_loss(self, x: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """Mean squared Zubov residual over the rows with label ``V < 1`` (0 if none)."""
        inside = target < 1.0
        if not bool(inside.any()):
            return torch.zeros((), dtype=target.dtype, device=target.device)
        r = zubov_residual(self.net, x[inside], self.f_and_W, self.alpha)
        return (r * r).mean()

    def total_loss(self, x: torch.Tensor, v: torch.Tensor) -> tuple[torch.Tensor, dict]:
        """Data loss plus ``self.pde_weight`` times the residual term; also the parts."""
        data = self.data_loss(self.net(x), v)
        parts: dict = {}
        loss = data
        if self.pde_weight > 0:
            pde = self.pde_loss(x, v)
            parts = {"train_data": data.detach(), "train_pde": pde.detach()}
            loss = loss + self.pde_weight * pde
        return loss, parts

    def training_step(self, batch, batch_idx):
        x, v = batch
        loss, parts = self.total_loss(x, v)
        n = x.shape[0]
        self.log("train_loss", loss, on_step=False, on_epoch=True, batch_size=n)
        for k, val in parts.items():
            self.log(k, val, on_step=False, on_epoch=True, batch_size=n)
        return loss

    def on_validation_epoch_start(self) -> None:
        self._val_sse, self._val_n = 0.0, 0

    def validation_step(self, batch, batch_idx):
        x, v = batch
        err = self.net(x) - v
        self._val_sse += float((err * err).sum())
        self._val_n += int(x.shape[0])

    def on_validation_epoch_end(self) -> None:
        mse = self._val_sse / max(self._val_n, 1)
        self.log("val_loss", mse, prog_bar=True)
        self.log("val_rmse", math.sqrt(mse))

    def configure_optimizers(self):
        opt_cls = torch.optim.Adam if self.cfg.optimizer == "adam" else torch.optim.AdamW
        opt = opt_cls(self.net.parameters(), lr=self.cfg.lr, weight_decay=self.cfg.weight_decay)
        if self.cfg.schedule == "none":
            return opt
        sched = torch.optim.lr_scheduler.CosineAnnealingLR(
            opt, T_max=self.cfg.max_epochs, eta_min=self.cfg.lr_min)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "epoch"}}


class ZubovDataModule(pl.LightningDataModule):
    """Train/validation loaders over data dicts ``{"x", "V", "kind"}`` (``kind`` unused).

    Batches are drawn by index from a ``TensorDataset`` (one gather per batch, no per-row
    collation); the training order is shuffled with a generator seeded by ``seed``;
    ``num_workers=0``.

    Parameters
    ----------
    train, val : dict
        Data sets; ``x`` of shape ``(N, dim)``, ``V`` of shape ``(N,)`` in [0, 1].
    dim : int
        State dimension (checked).
    batch_size : int
        Training batch size.
    seed : int
        Seed of the shuffling generator.
    val_batch_size : int, optional
        Validation batch size (default ``max(batch_size, 8192)``).
    """

    def __init__(self, train: dict, val: dict, dim: int, batch_size: int, seed: int = 0,
                 val_batch_size: Optional[int] = None):
        super().__init__()
        xt, vt = check_dataset(train, dim, "train")
        xv, vv = check_dataset(val, dim, "val")
        self.train_set = TensorDataset(torch.as_tensor(xt), torch.as_tensor(vt))
        self.val_set = TensorDataset(torch.as_tensor(xv), torch.as_tensor(vv))
        self.batch_size = int(batch_size)
        self.val_batch_size = int(val_batch_size or max(batch_size, 8192))
        self.seed = int(seed)

    def _loader(self, ds: TensorDataset, sampler) -> DataLoader:
        # batch_size=None: the BatchSampler yields index lists and TensorDataset gathers them
        return DataLoader(ds, sampler=sampler, batch_size=None, num_workers=0)

    def train_dataloader(self) -> DataLoader:
        gen = torch.Generator().manual_seed(self.seed)
        sampler = BatchSampler(RandomSampler(self.train_set, generator=gen), self.batch_size,
                               drop_last=False)
        return self._loader(self.train_set, sampler)

    def val_dataloader(self) -> DataLoader:
        sampler = BatchSampler(SequentialSampler(self.val_set), self.val_batch_size,
                               drop_last=False)
        return self._loader(self.val_set, sampler)
