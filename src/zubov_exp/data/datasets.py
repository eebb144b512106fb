"""Algorithm 2's data sets of one run: what identifies each split's file, where it lies, and
how its parts are read back together.

A split's rows are the box samples (stage ``generate``) and, with ``data.fault_on``, states
along a grid's fault-on trajectories (stage ``generate_fault_on``). Each part is one file,
``<outputs>/datasets/<system>-<split>[-fault_on]-<hash>.npz``, whose hash is a
:func:`~zubov_exp.data.shards.config_key` of everything that determines its rows (the
system's description, the split's sizes and seed, Algorithm 1's settings, the sampling box),
so that runs with the same data share one file. These names are a stored contract: the
committed DVC outputs refer to them, so what enters a hash must not change.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from zubov_exp.data.shards import config_key
from zubov_exp.point_kinds import PointKind
from zubov_exp.systems.base import Box, System

if TYPE_CHECKING:
    from zubov_exp.config import DataConfig

log = logging.getLogger(__name__)

#: the arrays of a data file that every part has (a fault-on file adds ``bus``, ``t_clear``)
ROW_KEYS = ("x", "V", "kind", "traj", "t", "status")

#: the parts :meth:`DataSets.load` reads
PARTS = ("all", "box", "fault_on")


def label_options(solver_kwargs: dict) -> dict:
    """Algorithm 1's settings that determine labels: ``solver_kwargs`` less ``alpha`` and
    ``batch_size`` (neither changes a label; ``alpha`` enters the key as its value)."""
    return {k: v for k, v in solver_kwargs.items() if k not in ("alpha", "batch_size")}


@dataclass(frozen=True)
class DataSets:
    """The data sets of one run: ``data`` (the ``data`` config), the system, the sampling
    ``box``, ``alpha`` (the value of ``zubov.alpha``), Algorithm 1's ``labels`` settings
    (:func:`label_options`) and the ``outputs`` folder (``paths.outputs``)."""

    data: "DataConfig"
    system: System
    box: Box
    alpha: float
    labels: dict
    outputs: Path

    @property
    def folder(self) -> Path:
        return Path(self.outputs) / "datasets"

    def split_options(self, split: str) -> dict:
        """Everything that determines one split's box samples (its file is keyed by their hash)."""
        dc, train = self.data, split == "train"
        n_traj = {"train": dc.n_traj_train, "calib": dc.n_traj_calib}.get(split)
        return dict(
            n_traj=dc.n_traj if n_traj is None else n_traj,
            seed=dc.splits()[split], alpha=self.alpha,
            k=dc.k_train if (train and dc.k_train is not None) else dc.k, sampler=dc.sampler,
            record_n=dc.record_n, record_t=dc.record_t,
            unstable_points=dc.unstable_points_train if train else 0,
            box=[self.box.low.tolist(), self.box.high.tolist()], **self.labels)

    def boundary_options(self, split: str) -> dict:
        """Bisection points are added to the training split only (``data.boundary_pairs``)."""
        dc = self.data
        if split != "train" or dc.n_boundary_pairs == 0:
            return {}
        return {"pairs": dc.n_boundary_pairs, "steps": dc.boundary_steps}

    def fault_on_options(self, split: str) -> dict:
        """Everything that determines one split's fault-on part (``data.fault_on``; {} if unset)."""
        fo = self.data.fault_on
        if fo is None:
            return {}
        opts = self.split_options(split)
        for key in ("n_traj", "sampler", "box"):
            opts.pop(key)
        dc, train = self.data, split == "train"
        n = fo.n_per_bus if train else fo.n_per_bus_eval
        pairs = fo.boundary_pairs if train else 0
        if dc.fault_on_per_bus_max is not None:  # the small profile's caps
            n = min(n, dc.fault_on_per_bus_max)
        if dc.boundary_pairs_max is not None:
            pairs = min(pairs, dc.boundary_pairs_max)
        return dict(opts, buses=[int(b) for b in fo.buses],
                    seed=int(config_key("fault_on", opts["seed"])[:8], 16), n_per_bus=n,
                    boundary_pairs=pairs, boundary_steps=dc.boundary_steps,
                    sampling=fo.sampling())

    def path(self, split: str, base: bool = False) -> Path:
        """``<outputs>/datasets/<system>-<split>-<hash>.npz``: runs with the same data share it.

        ``base``: the file without bisection points (shared by runs that differ only in those).
        """
        parts = [self.system.describe(), self.split_options(split)]
        extra = {} if base else self.boundary_options(split)
        key = config_key(*parts, extra) if extra else config_key(*parts)
        return self.folder / f"{self.system.name}-{split}-{key[:12]}.npz"

    def fault_on_path(self, split: str) -> Path:
        """``<outputs>/datasets/<system>-<split>-fault_on-<hash>.npz`` (keyed like :meth:`path`)."""
        key = config_key(self.system.describe(), self.fault_on_options(split))
        return self.folder / f"{self.system.name}-{split}-fault_on-{key[:12]}.npz"

    def load(self, split: str, part: str = "all") -> dict:
        """One split's rows: the box samples (``part="box"``), the fault-on ones
        (``"fault_on"``, empty without ``data.fault_on``) or both (``"all"``, the box rows
        first)."""
        if part not in PARTS:
            raise ValueError(f"part must be 'all', 'box' or 'fault_on', got {part!r}")
        paths = {"box": self.path(split)}
        if self.data.fault_on is not None:
            paths["fault_on"] = self.fault_on_path(split)
        keep = list(paths) if part == "all" else [part] if part in paths else []
        parts = []
        for name in keep:
            if not paths[name].exists():
                stage = "generate" if name == "box" else "generate_fault_on"
                raise FileNotFoundError(
                    f"no {split} data at {paths[name]}: run the '{stage}' stage first")
            parts.append(dict(np.load(paths[name])))
        if not parts:
            return {k: np.zeros((0, self.system.dim) if k == "x" else 0) for k in ROW_KEYS}
        if len(parts) == 1:
            return parts[0]
        return {k: np.concatenate([p[k] for p in parts]) for k in ROW_KEYS}

    def region(self, train: dict) -> tuple[np.ndarray, np.ndarray]:
        """The model's region box (input scaling, ``region_low/high``): the sampling box,
        grown to the training samples when ``data.fault_on`` puts some outside it."""
        if self.data.fault_on is None:
            return self.box.low, self.box.high
        xs = train["x"][train["kind"] == PointKind.SAMPLE]
        return np.minimum(self.box.low, xs.min(0)), np.maximum(self.box.high, xs.max(0))


def dataset_hash(data: dict) -> str:
    """A hash of a data set's ``x``, ``V`` and ``kind`` (the metrics name the data they saw):
    :func:`~zubov_exp.keys.config_key` of the three arrays."""
    return config_key(*(np.asarray(data[k]) for k in ("x", "V", "kind")))


def finished_file(path: Path, what: str) -> tuple[dict | None, float]:
    """A data file a run finished before, and the seconds it took (its ``.json``), or
    ``(None, 0.0)`` when it is not there yet."""
    if not path.exists():
        return None, 0.0
    log.info("%s: reusing %s", what, path)
    return dict(np.load(path)), json.loads(path.with_suffix(".json").read_text()).get("seconds", 0.0)


def training_arrays(data: dict, mask: Any = None) -> dict:
    """The arrays training needs (``x``, ``V``, ``kind``), optionally only the rows in ``mask``."""
    if mask is None:
        return {k: data[k] for k in ("x", "V", "kind")}
    return {k: data[k][mask] for k in ("x", "V", "kind")}
