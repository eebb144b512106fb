"""Algorithm 1 inside the app: resumable runs under ``outputs/<name>/<tag>-<key>/``."""

from __future__ import annotations

import numpy as np

from zubov_exp.app.context import Context
from zubov_exp.data.shards import config_key, run_sharded
from zubov_exp.solvers import zubov_values


def algorithm1(ctx: Context, x: np.ndarray, tag: str) -> dict:
    """Algorithm 1 on ``x`` with the configured solver, resumable under ``outputs/<name>/tag``."""
    kw = ctx.solver_kwargs()
    batch = kw.pop("batch_size")
    system = ctx.system  # the closure may travel to Dask workers: no ctx (tracker) in it

    def compute(rows, update, _start):
        res = zubov_values(system, rows, batch_size=batch, progress=update or False, **kw)
        return {"x": rows, "V": res.V, "I": res.I, "z": res.z, "status": res.status,
                "t_final": res.t_final, "n_steps": res.n_steps,
                "wall_time": np.full(len(rows), res.wall_time / max(len(rows), 1))}

    key = config_key(ctx.system.describe(), kw, x)
    # the key in the folder name lets runs with other settings keep their own shards
    return run_sharded(x, compute, ctx.outputs / f"{tag}-{key[:10]}", key, shard_size=ctx.cfg.shard_size,
                       progress=ctx.cfg.progress, desc=f"Algorithm 1 [{ctx.system.name}:{tag}]",
                       executor=ctx.executor())

