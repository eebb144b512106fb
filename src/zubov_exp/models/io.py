"""A trained ``V_NN`` with its metadata: evaluation on numpy arrays, save and load.

A saved model is a folder with two small files:

* ``model.pt`` -- the network's ``state_dict`` (weights and normalisation buffers),
* ``model.json`` -- everything needed to rebuild it (architecture, region, dim, state names,
  system name, alpha, M, training config), in plain JSON types and no paths,

so :func:`load_zubov_model` works on a copy of the folder anywhere (a fresh clone, a DVC cache).
"""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path
from typing import Any, Optional, Sequence

import numpy as np
import torch

from zubov_exp.models.config import NetworkConfig, TrainerConfig
from zubov_exp.models.network import ZubovNet, count_parameters

WEIGHTS_FILE = "model.pt"
META_FILE = "model.json"
FORMAT_VERSION = 1
#: Default level of :meth:`ZubovModel.predict_doa`, see there.
DEFAULT_LEVEL = 0.99


class ZubovModel:
    """A trained network ``V_NN`` plus what it was trained for.

    Parameters
    ----------
    net : ZubovNet
        The network.
    region_low, region_high : (dim,) array_like
        Region box of the training data.
    state_names : sequence of str, optional
        Names of the state components (default ``x1, x2, ...``).
    trainer : TrainerConfig or dict, optional
        How it was trained (metadata only).
    system : str, optional
        Name of the system.
    alpha, M : float, optional
        Algorithm 1's constants behind the labels ``V = tanh(alpha I)``.
    extra : dict, optional
        Further plain-type metadata (e.g. final metrics), saved with the model.
    """

    def __init__(self, net: ZubovNet, region_low, region_high, *,
                 state_names: Optional[Sequence[str]] = None,
                 trainer: TrainerConfig | dict | None = None, system: Optional[str] = None,
                 alpha: Optional[float] = None, M: Optional[float] = None,
                 extra: Optional[dict] = None):
        self.net = net.eval()
        self.dim = net.dim
        self.region_low = np.asarray(region_low, dtype=np.float64).reshape(-1)
        self.region_high = np.asarray(region_high, dtype=np.float64).reshape(-1)
        names = list(state_names) if state_names is not None else [
            f"x{i + 1}" for i in range(self.dim)]
        if len(names) != self.dim:
            raise ValueError(
                f"state_names has {len(names)} entries but the model has dim {self.dim}")
        self.state_names = names
        self.trainer = trainer.to_dict() if isinstance(trainer, TrainerConfig) else trainer
        self.system = system
        self.alpha = None if alpha is None else float(alpha)
        self.M = None if M is None else float(M)
        self.extra = dict(extra or {})

    @property
    def network(self) -> NetworkConfig:
        return self.net.cfg

    @property
    def n_parameters(self) -> int:
        return count_parameters(self.net)

    def check_states(self, x: Any) -> np.ndarray:
        """``x`` as a float64 ``(N, dim)`` array; ``(dim,)`` becomes ``(1, dim)``.

        Raises ``ValueError`` naming the bad shape or the first non-finite entry.
        """
        from zubov_exp.checks import state_batch

        return state_batch(x, self.dim, self.state_names, "x", f"this model (system {self.system!r})")

    def __call__(self, x: Any, batch_size: int = 65536) -> np.ndarray:
        """``V_NN(x)``: ``(N, dim)`` or ``(dim,)`` -> float64 ``(N,)`` (``(1,)`` for one state).

        The raw network output (not clipped to [0, 1] unless ``network.output`` says so).
        """
        arr = self.check_states(x)
        device = self.net.center.device
        self.net.eval()
        out = np.empty(arr.shape[0], dtype=np.float64)
        with torch.no_grad():
            for s in range(0, arr.shape[0], batch_size):
                xb = torch.as_tensor(arr[s:s + batch_size], device=device)
                out[s:s + batch_size] = self.net(xb).cpu().numpy()
        return out

    def predict_doa(self, x: Any, level: float = DEFAULT_LEVEL) -> np.ndarray:
        """``True`` where ``x`` is predicted inside the DOA, i.e. ``V_NN(x) < level``.

        The exact criterion is ``V(x) < 1``, but a network cannot separate ``V = 1 - 1e-9``
        from ``V = 1``. The default ``level = 0.99`` is the paper's outermost level curve:
        ``{V < 0.99}`` is an inner (conservative) estimate of the DOA, and a point with
        true ``V = 1`` is called stable only if the network errs by more than 0.01 there,
        about 5 times the paper's validation RMSE (2e-3). Raise ``level`` towards 1 to
        recover more of the DOA at the price of more false "stable" verdicts.
        """
        if not 0.0 < level <= 1.0:
            raise ValueError(f"level must lie in (0, 1], got {level!r}")
        return self(x) < level

    def metadata(self) -> dict:
        """Everything :func:`load_model` needs besides the weights (plain JSON types)."""
        return {
            "format_version": FORMAT_VERSION,
            "dim": self.dim,
            "state_names": self.state_names,
            "network": self.network.to_dict(),
            "region_low": self.region_low.tolist(),
            "region_high": self.region_high.tolist(),
            "system": self.system,
            "alpha": self.alpha,
            "M": self.M,
            "trainer": self.trainer,
            "n_parameters": self.n_parameters,
            "extra": self.extra,
        }

    def __repr__(self) -> str:
        c = self.network
        return (f"ZubovModel(system={self.system!r}, dim={self.dim}, {c.depth}x{c.width} "
                f"{c.activation}, {self.n_parameters} parameters)")


def save_model(model: ZubovModel, folder: str | Path) -> Path:
    """Write ``model.pt`` and ``model.json`` into ``folder`` (created); return the folder."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu().clone() for k, v in model.net.state_dict().items()}
    torch.save(state, folder / WEIGHTS_FILE)
    meta = model.metadata()
    (folder / META_FILE).write_text(json.dumps(meta, indent=2, default=_plain) + "\n")
    return folder


def _plain(obj: Any):
    if isinstance(obj, (np.integer, np.floating)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"model metadata must be plain JSON types; got {type(obj).__name__}: {obj!r}")


def load_zubov_model(folder: str | Path, device: str = "cpu") -> ZubovModel:
    """Rebuild a :class:`ZubovModel` saved by :func:`save_model` from ``folder`` alone.

    :func:`zubov_exp.models.load_model` reads this kind and the classifier + regressor pair
    (:mod:`zubov_exp.models.composite`).
    """
    folder = Path(folder)
    missing = [n for n in (WEIGHTS_FILE, META_FILE) if not (folder / n).is_file()]
    if missing:
        raise FileNotFoundError(
            f"{folder} is not a saved ZubovModel: missing {missing} (expected {WEIGHTS_FILE} "
            f"and {META_FILE}, written by save_model)"
        )
    meta = json.loads((folder / META_FILE).read_text())
    version = meta.get("format_version")
    if version != FORMAT_VERSION:
        raise ValueError(
            f"{folder / META_FILE}: format_version {version!r}, expected {FORMAT_VERSION}")
    known = {f.name for f in fields(NetworkConfig)}
    unknown = sorted(set(meta["network"]) - known)
    if unknown:
        raise ValueError(
            f"{folder / META_FILE}: unknown network keys {unknown}; known: {sorted(known)}")
    cfg = NetworkConfig(**meta["network"])
    net = ZubovNet(int(meta["dim"]), cfg, meta["region_low"], meta["region_high"])
    state = torch.load(folder / WEIGHTS_FILE, map_location=device, weights_only=True)
    net.load_state_dict(state)
    net.to(device)
    return ZubovModel(net, meta["region_low"], meta["region_high"],
                      state_names=meta.get("state_names"), trainer=meta.get("trainer"),
                      system=meta.get("system"), alpha=meta.get("alpha"), M=meta.get("M"),
                      extra=meta.get("extra"))
