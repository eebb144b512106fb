"""Typed configs of Algorithm 2: the network (``conf/network/*.yaml``) and its training
(``conf/trainer/*.yaml``).

The YAML keys equal the dataclass fields, so the app can merge these dataclasses into its
typed config under the keys ``network`` and ``trainer``. Every range check lives in
``__post_init__`` and raises :class:`zubov_exp.config.ConfigError` naming the key, the bad
value and what was expected.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any, Optional

from zubov_exp.errors import ConfigError

ACTIVATIONS = ("tanh", "relu", "silu", "gelu", "softplus")
OUTPUTS = ("linear", "sigmoid", "clamp")
INPUTS = ("state", "angle_diff", "angle_trig")
#: inputs built from the angles (they need ``angle_indices``)
ANGLE_INPUTS = ("angle_diff", "angle_trig")
DTYPES = ("float64", "float32")
OPTIMIZERS = ("adam", "adamw")
SCHEDULES = ("cosine", "none")
LOSSES = ("mse", "l1")
ACCELERATORS = ("cpu", "gpu", "auto")


def _choice(owner: str, key: str, value: Any, choices: tuple) -> None:
    if value not in choices:
        raise ConfigError(f"{owner}.{key} must be one of {list(choices)}, got {value!r}")


def _int_at_least(owner: str, key: str, value: Any, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigError(f"{owner}.{key} must be an integer >= {low}, got {value!r}")


def _real(owner: str, key: str, value: Any, *, positive: bool) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or (value <= 0 if positive else value < 0):
        rule = "a positive finite number" if positive else "a finite number >= 0"
        raise ConfigError(f"{owner}.{key} must be {rule}, got {value!r}")


@dataclass
class NetworkConfig:
    """The feedforward network ``V_NN`` of Algorithm 2 (paper: 16 hidden layers x 40 tanh).

    Attributes
    ----------
    name : str
        Label of the configuration (the YAML file's stem).
    depth : int
        Number of hidden layers.
    width : int
        Neurons per hidden layer.
    activation : str
        One of ``tanh``, ``relu``, ``silu``, ``gelu``, ``softplus``.
    residual : bool
        Hidden layers 2..depth become ``h <- h + act(W h + b)`` (same width).
    output : str
        ``linear`` (the paper), ``sigmoid`` (squashed to (0, 1)) or ``clamp`` (clipped to
        [0, 1] with a straight-through gradient, so a clipped point still learns).
    input : str
        ``state``: the network sees the state. ``angle_diff``: the angles listed in
        ``angle_indices`` are replaced by their difference to the *last* listed angle, which
        is dropped (input dimension ``dim - 1``); ``V`` of a power system is then invariant,
        by construction, to a common shift of all angles (its equilibria form a line).
        ``angle_trig``: as ``angle_diff`` but each difference ``d`` enters as ``(sin d, cos d)``
        (input dimension ``dim - 1 + n_angles - 1``): also 2 pi periodic in every angle, as
        the swing equations are, so trajectories that slip a pole and settle on a shifted
        equilibrium map back into the region.
    angle_indices : list[int] or None
        State indices of the angles (needed by ``angle_diff`` and ``angle_trig``, e.g.
        ``[1, 3, ..., 19]`` for ``x = [omega_1, delta_1, ..., omega_10, delta_10]``).
        ``None`` (the conf/network files): the system's ``angle_indices``, see
        :meth:`for_system`.
    dtype : str
        ``float64`` or ``float32`` for the weights; the input normalisation is float64.
    """

    name: str = "paper"
    depth: int = 16
    width: int = 40
    activation: str = "tanh"
    residual: bool = False
    output: str = "linear"
    input: str = "state"
    angle_indices: Optional[list[int]] = None
    dtype: str = "float64"

    def __post_init__(self) -> None:
        own = "network"
        _int_at_least(own, "depth", self.depth, 1)
        _int_at_least(own, "width", self.width, 1)
        _choice(own, "activation", self.activation, ACTIVATIONS)
        _choice(own, "output", self.output, OUTPUTS)
        _choice(own, "input", self.input, INPUTS)
        _choice(own, "dtype", self.dtype, DTYPES)
        if not isinstance(self.residual, bool):
            raise ConfigError(f"network.residual must be true or false, got {self.residual!r}")
        if self.angle_indices is not None:
            idx = list(self.angle_indices)
            for i in idx:
                _int_at_least(own, "angle_indices[]", i, 0)
            if len(idx) < 2 or len(set(idx)) != len(idx):
                raise ConfigError(
                    f"network.angle_indices must list at least 2 distinct state indices, "
                    f"got {idx!r}"
                )
            self.angle_indices = [int(i) for i in idx]

    def needs_angles(self) -> bool:
        return self.input in ANGLE_INPUTS

    def for_system(self, system: Any) -> "NetworkConfig":
        """This config with ``angle_indices`` taken from ``system.angle_indices`` (a fact of
        the system) where the input needs them and none are set here."""
        if not self.needs_angles() or self.angle_indices is not None:
            return self
        idx = getattr(system, "angle_indices", None)
        if idx is None:
            raise ConfigError(
                f"network.input={self.input!r} needs angle indices, but system "
                f"{getattr(system, 'name', system)!r} has no angle_indices; set network.angle_indices")
        return replace(self, angle_indices=[int(i) for i in idx])

    def to_dict(self) -> dict:
        """Plain-type copy (for ``model.json`` and MLflow params)."""
        return asdict(self)


@dataclass
class TrainerConfig:
    """How ``V_NN`` is fitted: Adam (+ cosine decay) on mini-batches, then optional L-BFGS.

    Attributes
    ----------
    name : str
        Label of the configuration (the YAML file's stem).
    optimizer : str
        ``adam`` or ``adamw``.
    lr, lr_min : float
        Initial learning rate and the floor of the cosine schedule.
    weight_decay : float
        L2 penalty (decoupled for ``adamw``).
    batch_size : int
        Mini-batch size of the Adam phase.
    max_epochs : int
        Epoch cap of the Adam phase (also the cosine period).
    schedule : str
        ``cosine`` (stepped once per epoch) or ``none``.
    lbfgs_steps : int
        Outer L-BFGS steps after Adam (0 = none), full batch, strong-Wolfe line search; the
        validation loss is checked after each and the best weights are kept.
    lbfgs_max_iter : int
        Inner iterations per outer L-BFGS step.
    early_stopping_patience : int or None
        Epochs without a better ``val_loss`` before Adam stops; ``None`` or 0 disables.
    seed : int
        Seeds initialisation and shuffling (``lightning.seed_everything``).
    loss : str
        Data term: ``mse`` (the paper) or ``l1``.
    pde_weight : float
        Weight of the Zubov-residual term ``(grad V . f + alpha W (1 - V^2))^2`` on the
        points with label ``V < 1`` (0 = pure regression, the paper). With
        ``pde_finetune_epochs > 0`` it applies in the fine-tuning phase only.
    pde_finetune_epochs : int
        0 (default): the PDE term (if any) is part of the loss from the start. ``n > 0``: a
        second phase. Adam (and L-BFGS, if any) then fit the data loss alone, and ``n``
        epochs of Adam at the constant rate ``pde_finetune_lr`` follow on the data loss plus
        ``pde_weight`` times the PDE term, keeping the last weights (the PDE term trades
        some data fit for ``grad V . f < 0``, so the best-on-validation choice would undo
        it). Starting the PDE term from a well-fitted network at a low rate leaves the fit
        nearly as it is while it pushes ``grad V . f`` below 0 where the data loss alone
        left it near 0; needs ``pde_weight > 0``.
    pde_finetune_lr : float
        Learning rate of that phase (Adam, no schedule); must be below ``lr``.
    num_threads : int
        ``torch.set_num_threads`` during training (restored afterwards). 1 (the conf/trainer
        files leave it to this default): the training runs beside other processes on a shared
        machine, where more threads than free cores slow each epoch down a great deal
        (benchmarks/README.md, "Training threads").
    log_every_n_steps : int
        Passed to ``lightning.Trainer``.
    accelerator : str
        ``cpu``; ``gpu`` or ``auto`` use CUDA when it is available (else the CPU).
    """

    name: str = "paper"
    optimizer: str = "adam"
    lr: float = 1.0e-3
    lr_min: float = 0.0
    weight_decay: float = 0.0
    batch_size: int = 512
    max_epochs: int = 300
    schedule: str = "cosine"
    lbfgs_steps: int = 0
    lbfgs_max_iter: int = 20
    early_stopping_patience: Optional[int] = 50
    seed: int = 0
    loss: str = "mse"
    pde_weight: float = 0.0
    pde_finetune_epochs: int = 0
    pde_finetune_lr: float = 1.0e-4
    num_threads: int = 1
    log_every_n_steps: int = 50
    accelerator: str = "cpu"

    def __post_init__(self) -> None:
        own = "trainer"
        _choice(own, "optimizer", self.optimizer, OPTIMIZERS)
        _choice(own, "schedule", self.schedule, SCHEDULES)
        _choice(own, "loss", self.loss, LOSSES)
        _choice(own, "accelerator", self.accelerator, ACCELERATORS)
        _real(own, "lr", self.lr, positive=True)
        _real(own, "lr_min", self.lr_min, positive=False)
        if self.lr_min >= self.lr:
            raise ConfigError(
                f"trainer.lr_min must be below trainer.lr={self.lr}, got {self.lr_min!r}"
            )
        _real(own, "weight_decay", self.weight_decay, positive=False)
        _real(own, "pde_weight", self.pde_weight, positive=False)
        _int_at_least(own, "pde_finetune_epochs", self.pde_finetune_epochs, 0)
        _real(own, "pde_finetune_lr", self.pde_finetune_lr, positive=True)
        if self.pde_finetune_lr >= self.lr:
            raise ConfigError(
                f"trainer.pde_finetune_lr must be below trainer.lr={self.lr}, "
                f"got {self.pde_finetune_lr!r}")
        if self.pde_finetune_epochs > 0 and self.pde_weight <= 0:
            raise ConfigError(
                f"trainer.pde_finetune_epochs={self.pde_finetune_epochs} needs "
                f"trainer.pde_weight > 0, got {self.pde_weight!r}")
        _int_at_least(own, "batch_size", self.batch_size, 1)
        _int_at_least(own, "max_epochs", self.max_epochs, 1)
        _int_at_least(own, "lbfgs_steps", self.lbfgs_steps, 0)
        _int_at_least(own, "lbfgs_max_iter", self.lbfgs_max_iter, 1)
        _int_at_least(own, "seed", self.seed, 0)
        _int_at_least(own, "num_threads", self.num_threads, 1)
        _int_at_least(own, "log_every_n_steps", self.log_every_n_steps, 1)
        if self.early_stopping_patience is not None:
            _int_at_least(own, "early_stopping_patience", self.early_stopping_patience, 0)

    def to_dict(self) -> dict:
        """Plain-type copy (for ``model.json`` and MLflow params)."""
        return asdict(self)
