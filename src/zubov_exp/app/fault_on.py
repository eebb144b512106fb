"""App stage ``generate_fault_on``: the fault-on part of the Algorithm 2 data (``data.fault_on``).

States along the fault-on trajectories of a grid's faults (NE39 or any SwingGrid;
:mod:`zubov_exp.data.fault_on`),
labelled by Algorithm 1 like the box samples of stage ``generate`` and stored beside them
(``outputs/datasets/<system>-<split>-fault_on-<hash>.npz``,
:meth:`~zubov_exp.data.datasets.DataSets.fault_on_path`); ``train`` and ``evaluate`` read both
parts (:meth:`~zubov_exp.data.datasets.DataSets.load`). A module of its own, like ``cct``, so that only
the pipeline stages that run it depend on the fault-on sampler and the fault networks.
"""

from __future__ import annotations

import json
import logging
import shutil
import time

import numpy as np

from zubov_exp.app.context import Context
from zubov_exp.app.datasets import datasets_of
from zubov_exp.app.registry import stage
from zubov_exp.config import ConfigError
from zubov_exp.data.boundary import add_boundary_points
from zubov_exp.data.datasets import ROW_KEYS, dataset_hash, finished_file
from zubov_exp.data.shards import config_key, save_atomic
from zubov_exp.point_kinds import PointKind
from zubov_exp.systems.base import Box

log = logging.getLogger(__name__)


@stage("generate_fault_on")
def run_generate_fault_on(ctx: Context) -> dict:
    """The fault-on part of every split (training, validation, and calibration if set)."""
    if ctx.cfg.data.fault_on is None:
        raise ConfigError("stage 'generate_fault_on' needs data.fault_on (the faults whose "
                          "fault-on trajectories to sample), got null")
    if not getattr(ctx.system, "is_grid", False):
        raise ConfigError(f"data.fault_on samples a power grid's fault-on trajectories; system "
                          f"{ctx.system.name!r} is no grid (a SwingGrid such as ne39)")
    metrics = {}
    for split in ctx.cfg.data.splits():
        metrics.update({f"{split}_{k}": v for k, v in generate_fault_on_split(ctx, split).items()})
    ctx.write_metrics("generate_fault_on", metrics)
    return metrics


def generate_fault_on_split(ctx: Context, split: str) -> dict:
    """The split's fault-on part (``data.fault_on``): states along the fault-on trajectories,
    Algorithm 1's labels and trajectory points, and (training) bisection points; resumable
    like the box part. Returns its metrics."""
    from zubov_exp.data.fault_on import fault_on_states
    from zubov_exp.data.generate import label_states

    cfg, datasets = ctx.cfg, datasets_of(ctx)
    opts, path = datasets.fault_on_options(split), datasets.fault_on_path(split)
    data, done = finished_file(path, f"{split} set, fault-on part")
    t0 = time.perf_counter() - done
    if data is None:
        label = {k: opts[k] for k in ("alpha", "k", "record_n", "record_t", "unstable_points")}
        states = fault_on_states(ctx.system, opts["buses"], opts["n_per_bus"], opts["seed"],
                                 **opts["sampling"])
        data = label_states(ctx.system, states.x, key=config_key(ctx.system.describe(), opts),
                            seed=opts["seed"], folder=path.with_suffix(".shards"),
                            shard_size=cfg.shard_size, progress=cfg.progress,
                            desc=f"generate: {split} set, fault-on states [{ctx.system.name}]",
                            executor=ctx.executor(), batch_size=cfg.solver.batch_size,
                            **label, **datasets.labels)
        data = {key: data[key] for key in ROW_KEYS}
        if opts["boundary_pairs"]:
            box = Box(states.x.min(0), states.x.max(0))
            data = add_boundary_points(ctx.system, data, opts["boundary_pairs"],
                                       opts["boundary_steps"], box, seed=opts["seed"],
                                       alpha=opts["alpha"],
                                       state_path=path.with_suffix(".bisect.npz"),
                                       progress=cfg.progress, **datasets.labels)
        # the fault and clearing time of each row's sampled state (bisection rows: -1, NaN)
        traj = data["traj"]
        data["bus"] = np.where(traj >= 0, states.bus[np.maximum(traj, 0)], -1)
        data["t_clear"] = np.where(traj >= 0, states.t_clear[np.maximum(traj, 0)], np.nan)
        save_atomic(path, data)
        shutil.rmtree(path.with_suffix(".shards"), ignore_errors=True)
    seconds = time.perf_counter() - t0
    sample = data["kind"] == PointKind.SAMPLE
    info = {"size": int(len(data["V"])), "n_states": int(sample.sum()),
            "n_stable": int((data["V"][sample] < 1).sum()),
            "n_boundary_points": int((data["kind"] == PointKind.BOUNDARY).sum()),
            "hash": dataset_hash(data), "file": path.name}
    path.with_suffix(".json").write_text(json.dumps({**info, "seconds": seconds}, indent=2) + "\n")
    log.info("%s set, fault-on part: %d points (%d of %d states stable), %.1f s", split,
             info["size"], info["n_stable"], info["n_states"], seconds)
    return {**info, "seconds": seconds}
