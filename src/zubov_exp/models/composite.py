"""A stable/unstable classifier beside a regressor for the stable part.

``V_NN(x) = 1`` where the classifier's score ``p(x)`` (trained on ``1{V = 1}``) exceeds the
threshold ``theta``, and the regressor's value (clipped to [0, 1]) elsewhere. ``theta`` is
calibrated on a separate data set so that at most a target fraction of its unstable samples
score below it (false stable, the dangerous error). Saved as a folder with ``composite.json``
and the two models in ``classifier/`` and ``regressor/``; :func:`load_model` reads either kind
(this module builds on :mod:`zubov_exp.models.io`, never the other way round).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from zubov_exp.models.io import DEFAULT_LEVEL, ZubovModel, load_zubov_model, save_model

COMPOSITE_FILE = "composite.json"


class CompositeModel:
    """Same interface as :class:`~zubov_exp.models.io.ZubovModel`: ``model(x) -> V_NN``."""

    def __init__(self, classifier, regressor, theta: float, info: dict | None = None):
        if classifier.dim != regressor.dim:
            raise ValueError(f"classifier dim {classifier.dim} != regressor dim {regressor.dim}")
        if not 0 < theta < 1:
            raise ValueError(f"threshold theta must lie in (0, 1), got {theta}")
        self.classifier, self.regressor = classifier, regressor
        self.theta = float(theta)
        self.info = dict(info or {})
        self.dim = regressor.dim
        self.alpha, self.M = regressor.alpha, regressor.M
        self.system = regressor.system

    @property
    def n_parameters(self) -> int:
        return int(self.classifier.n_parameters + self.regressor.n_parameters)

    def unstable_score(self, x: Any) -> np.ndarray:
        return self.classifier(x)

    def __call__(self, x: Any, batch_size: int = 65536) -> np.ndarray:
        v = np.clip(self.regressor(x, batch_size=batch_size), 0.0, 1.0)
        return np.where(self.classifier(x, batch_size=batch_size) > self.theta, 1.0, v)

    def predict_doa(self, x: Any, level: float = DEFAULT_LEVEL) -> np.ndarray:
        if not 0 < level <= 1:
            raise ValueError(f"level must lie in (0, 1], got {level}")
        return self(x) < level

    def __repr__(self) -> str:
        return (f"CompositeModel(system={self.system!r}, dim={self.dim}, theta={self.theta:.4g}, "
                f"{self.n_parameters} parameters)")


def calibrate_threshold(score_unstable: np.ndarray, target: float) -> float:
    """Largest ``theta <= 0.5`` leaving at most ``target`` of these unstable scores <= theta."""
    s = np.sort(np.asarray(score_unstable, dtype=np.float64))
    if s.size == 0:
        return 0.5
    k = int(np.floor(target * s.size))  # this many may fall at or below theta
    theta = 0.5 if k >= s.size else float(np.nextafter(s[k], -np.inf))
    return float(np.clip(min(theta, 0.5), 1e-6, 0.5))


def save_composite(model: CompositeModel, folder: str | Path) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    save_model(model.classifier, folder / "classifier")
    save_model(model.regressor, folder / "regressor")
    (folder / COMPOSITE_FILE).write_text(
        json.dumps({"theta": model.theta, **model.info}, indent=2) + "\n")
    return folder


def load_composite(folder: str | Path, device: str = "cpu") -> CompositeModel:
    folder = Path(folder)
    meta = json.loads((folder / COMPOSITE_FILE).read_text())
    theta = meta.pop("theta")
    return CompositeModel(load_zubov_model(folder / "classifier", device),
                          load_zubov_model(folder / "regressor", device), theta, meta)


def load_model(folder: str | Path, device: str = "cpu") -> ZubovModel | CompositeModel:
    """A saved model from ``folder`` alone: a :class:`CompositeModel` where the folder holds
    ``composite.json``, else a :class:`~zubov_exp.models.io.ZubovModel` (same interface)."""
    if (Path(folder) / COMPOSITE_FILE).is_file():
        return load_composite(folder, device)
    return load_zubov_model(folder, device)
