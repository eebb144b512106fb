"""A stable/unstable classifier beside a regressor for the stable part.

``V_NN(x) = 1`` where the classifier's score ``p(x)`` (trained on ``1{V = 1}``) exceeds the
threshold ``theta``, and the regressor's value (clipped to [0, 1]) elsewhere. ``theta`` is
calibrated on a separate data set so that at most a target fraction of its unstable samples
score below it (false stable, the dangerous error). Saved as a folder with ``composite.json``
and the two models in ``classifier/`` and ``regressor/``; :func:`load_model` reads either kind
(this module builds on :mod:`zubov_exp.models.io`, never the other way round).

``model(x)`` checks and converts the states once and runs the classifier and the regressor on
the same batches in one loop (:func:`~zubov_exp.models.io.evaluate_nets`, one feature map for
both where they share it); in float64 the values are bit for bit those of
``np.where(classifier(x) > theta, 1, np.clip(regressor(x), 0, 1))``.
``load_model(folder, dtype="float32")`` or ``model.astype("float32")`` casts both networks'
weights (see :meth:`ZubovModel.astype <zubov_exp.models.io.ZubovModel.astype>`).

The composite's region is the box both networks were trained on (the intersection of the
two, which the training stage makes equal); ``in_region`` and ``predict_doa`` (no state
outside it called stable, the certified level by default) follow
:class:`~zubov_exp.models.io.ZubovModel`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Optional

import numpy as np

from zubov_exp.models.io import (
    DEFAULT_BATCH,
    ZubovModel,
    certified_level,
    check_dtype,
    evaluate_nets,
    feature_sharing,
    load_certificate,
    load_zubov_model,
    nets_region_mask,
    region_verdict,
    save_model,
)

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
        self.state_names = list(regressor.state_names)
        #: the box both networks were trained on: the intersection of their regions
        self.region_low = np.maximum(classifier.region_low, regressor.region_low)
        self.region_high = np.minimum(classifier.region_high, regressor.region_high)
        #: the attached certificate (:func:`~zubov_exp.models.io.load_certificate`), or None
        self.certificate: Optional[dict] = None
        self._share = None  # feature_sharing of the two nets (both fixed once built)

    @property
    def n_parameters(self) -> int:
        return int(self.classifier.n_parameters + self.regressor.n_parameters)

    @property
    def dtype(self) -> str:
        """The weights' dtype, ``"float64"`` (the default) or ``"float32"`` (see :meth:`astype`)."""
        a, b = self.classifier.dtype, self.regressor.dtype
        return a if a == b else f"mixed (classifier {a}, regressor {b})"

    def astype(self, dtype: str) -> "CompositeModel":
        """A copy with both networks' weights cast to ``dtype`` (``"float64"`` or
        ``"float32"``), as :meth:`ZubovModel.astype <zubov_exp.models.io.ZubovModel.astype>`;
        ``theta`` and the float64 feature map unchanged, outputs float64."""
        check_dtype(dtype)
        out = CompositeModel(self.classifier.astype(dtype), self.regressor.astype(dtype),
                             self.theta, self.info)
        out.certificate = None if self.certificate is None else dict(self.certificate)
        return out

    def check_states(self, x: Any) -> np.ndarray:
        """``x`` as a checked float64 ``(N, dim)`` array (the regressor's check)."""
        return self.regressor.check_states(x)

    def unstable_score(self, x: Any) -> np.ndarray:
        return self.classifier(x)

    def parts(self, x: Any, batch_size: int = DEFAULT_BATCH) -> tuple[np.ndarray, np.ndarray]:
        """``(classifier score p(x), raw regressor value)``, both float64 ``(N,)``, in one pass
        (the values of ``classifier(x)`` and ``regressor(x)``)."""
        arr = self.regressor.check_states(x)
        nets = [self.classifier.net, self.regressor.net]
        if self._share is None:  # which feature map the two share: asked once, not per call
            self._share = feature_sharing(nets)
        p, r = evaluate_nets(nets, arr, batch_size, share=self._share)
        return p, r

    def __call__(self, x: Any, batch_size: int = DEFAULT_BATCH) -> np.ndarray:
        """``V_NN(x)``: 1 where ``p(x) > theta``, the regressor's value clipped to [0, 1]
        elsewhere; ``(N, dim)`` or ``(dim,)`` -> float64 ``(N,)``. Both networks in one pass
        over the batches of ``batch_size`` states."""
        p, r = self.parts(x, batch_size)
        return np.where(p > self.theta, 1.0, np.clip(r, 0.0, 1.0))

    @property
    def nets(self) -> list:
        return [self.classifier.net, self.regressor.net]

    def in_region(self, x: Any) -> np.ndarray:
        """``True`` for each state of ``x`` inside the closed region box of both networks,
        each in its own coordinates (see :meth:`ZubovModel.in_region
        <zubov_exp.models.io.ZubovModel.in_region>`)."""
        return nets_region_mask(self.nets, self.check_states(x), self.region_low,
                                self.region_high, self.state_names)

    def verdict_level(self, level: Optional[float] = None) -> tuple[float, str]:
        """``(level, why)``: as :meth:`ZubovModel.verdict_level
        <zubov_exp.models.io.ZubovModel.verdict_level>`."""
        return certified_level(self.certificate, level)

    def predict_doa(self, x: Any, level: Optional[float] = None,
                    outside: str = "unstable") -> np.ndarray:
        """``True`` where ``V_NN(x) < level`` and ``x`` lies in the region; ``level`` and
        ``outside`` as :meth:`ZubovModel.predict_doa
        <zubov_exp.models.io.ZubovModel.predict_doa>`."""
        return region_verdict(self, x, level, outside)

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


def calibrate_false_unstable(score_stable: np.ndarray, target: float) -> float:
    """Smallest sampled ``theta`` leaving at most ``target`` of these stable scores above it
    (``p > theta`` is called unstable), within [1e-6, 1 - 1e-6]."""
    s = np.sort(np.asarray(score_stable, dtype=np.float64))
    if s.size == 0:
        return 0.5
    k = int(np.floor(target * s.size))  # this many may score above theta
    theta = float(s[s.size - k - 1]) if k < s.size else 0.0
    return float(np.clip(theta, 1e-6, 1 - 1e-6))


def calibrate_composite(classifier, regressor, calib: dict, false_stable_target: float,
                        threshold: Optional[float] = None,
                        false_unstable_target: Optional[float] = None) -> CompositeModel:
    """The composite of a trained ``classifier`` and ``regressor``, its threshold calibrated on
    the samples ``calib`` (``x``, ``V``) of the calibration split.

    ``theta`` is :func:`calibrate_threshold` of the unstable samples' scores at
    ``false_stable_target``, unless ``threshold`` fixes it, or, with
    ``false_unstable_target``, :func:`calibrate_false_unstable` of the stable samples' scores
    (the config then leaves ``threshold`` null). ``model.info`` records the targets, the
    calibrated threshold, the rates it leaves on ``calib`` and the sample counts.
    """
    x, V = calib["x"], calib["V"]
    unstable = V >= 1
    score = classifier(x[unstable])
    calibrated = calibrate_threshold(score, false_stable_target)
    theta = calibrated if threshold is None else threshold
    extra = {}
    if false_unstable_target is not None:
        score_stable = classifier(x[V < 1])
        theta = calibrate_false_unstable(score_stable, false_unstable_target)
        extra = {"false_unstable_target": false_unstable_target,
                 "calib_false_unstable_rate": float(np.mean(score_stable > theta)),
                 "n_calib_stable": int(score_stable.size)}
    return CompositeModel(classifier, regressor, theta, {
        "false_stable_target": false_stable_target, "calibrated_theta": calibrated,
        "calib_false_stable_rate": float(np.mean(score <= theta)),
        "n_calib_unstable": int(unstable.sum()), **extra})


def save_composite(model: CompositeModel, folder: str | Path) -> Path:
    """Write the two networks (:func:`~zubov_exp.models.io.save_model`) into ``classifier/``
    and ``regressor/`` of ``folder`` and ``theta`` with ``model.info`` into
    ``composite.json``; return the folder (what :func:`load_composite` reads)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    save_model(model.classifier, folder / "classifier")
    save_model(model.regressor, folder / "regressor")
    (folder / COMPOSITE_FILE).write_text(
        json.dumps({"theta": model.theta, **model.info}, indent=2) + "\n")
    return folder


def load_composite(folder: str | Path, device: str = "cpu",
                   dtype: Optional[str] = None) -> CompositeModel:
    if dtype is not None:
        check_dtype(dtype)
    folder = Path(folder)
    meta = json.loads((folder / COMPOSITE_FILE).read_text())
    theta = meta.pop("theta")
    model = CompositeModel(load_zubov_model(folder / "classifier", device, dtype),
                           load_zubov_model(folder / "regressor", device, dtype), theta, meta)
    model.certificate = load_certificate(folder)
    return model


def load_model(folder: str | Path, device: str = "cpu",
               dtype: Optional[str] = None) -> ZubovModel | CompositeModel:
    """A saved model from ``folder`` alone: a :class:`CompositeModel` where the folder holds
    ``composite.json``, else a :class:`~zubov_exp.models.io.ZubovModel` (same interface).

    ``dtype="float32"`` casts the weights to float32 (less time per state; the feature map
    and normalisation stay float64, outputs are float64; error against float64 in
    benchmarks/README.md); ``None`` (default) keeps the saved float64 weights, whose results
    are bit for bit those of the stages. Anything but ``None``, ``"float64"`` and
    ``"float32"`` raises ``ValueError``. A certificate attached beside the folder
    (``<folder>.certificate.json`` whose fingerprint matches,
    :func:`~zubov_exp.models.io.load_certificate`) becomes ``model.certificate``, and
    ``predict_doa`` uses its level by default."""
    if (Path(folder) / COMPOSITE_FILE).is_file():
        return load_composite(folder, device, dtype)
    return load_zubov_model(folder, device, dtype)
