"""Resumable, sharded computation over the rows of an array.

Long Algorithm 1 runs are cut into shards of ``shard_size`` rows; each finished shard is
written atomically (temporary file, then rename) as ``shard_00012.npz`` next to a
``meta.json`` that records the key of the computation (a hash of everything that determines
the result). A rerun with the same key loads the finished shards and computes only the rest,
so an interrupted job loses at most the shard in flight; a different key starts afresh.

The shards run on an executor (:mod:`zubov_exp.executors`: ``serial`` in this process, or
``dask``); each finished shard is written here, by the caller's process, as soon as it
arrives, so the files and the resume are the same whichever executor computed them.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Callable

import numpy as np

from zubov_exp.executors import SerialExecutor, make_executor
from zubov_exp.keys import config_key  # noqa: F401 - re-exported: data names its files with it


def save_atomic(path: Path, arrays: dict) -> None:
    """``np.savez`` to ``path`` through a temporary file renamed into place, so that a reader
    (or an interrupted writer) never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")  # processes writing side by side never share one
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def _remote_shard(task: tuple) -> dict:
    """One shard on a worker: no progress callback crosses the process boundary."""
    compute, rows, start = task
    return compute(rows, None, start)


def run_sharded(
    x: np.ndarray,
    compute: Callable[..., dict],
    folder: str | Path,
    key: str,
    *,
    shard_size: int = 1000,
    progress: bool = False,
    desc: str = "shards",
    executor=None,
) -> dict:
    """Apply ``compute(rows, update, start)`` shard by shard.

    ``start`` is the index of the shard's first row in ``x``; ``compute`` returns a dict of
    arrays (each with its own first axis, e.g. more rows than it was given) and may call
    ``update(k)`` as rows finish (drives the progress bar). ``executor`` (a name, a config
    node or an :class:`~zubov_exp.executors.Executor`; default serial) runs the shards; on
    another process ``update`` is None and the bar advances shard by shard as they arrive.

    Returns the concatenation of every shard's arrays, in row order.
    """
    folder = Path(folder)
    meta_path = folder / "meta.json"
    n_shards = max(1, -(-len(x) // shard_size))
    meta = {"key": key, "n_rows": int(len(x)), "shard_size": int(shard_size), "n_shards": n_shards}
    if meta_path.exists():
        old = json.loads(meta_path.read_text())
        if old != meta:
            shutil.rmtree(folder)
    folder.mkdir(parents=True, exist_ok=True)
    meta_path.write_text(json.dumps(meta, indent=1))

    paths = [folder / f"shard_{i:05d}.npz" for i in range(n_shards)]
    todo = [i for i, p in enumerate(paths) if not p.exists()]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        done_rows = sum(min(shard_size, len(x) - i * shard_size) for i in range(n_shards) if i not in todo)
        bar = tqdm(total=len(x), initial=done_rows, unit="pt", desc=desc)
    ex, owned = make_executor(executor)
    try:
        if isinstance(ex, SerialExecutor):
            for i in todo:
                rows = x[i * shard_size:(i + 1) * shard_size]
                save_atomic(paths[i], compute(rows, bar.update if bar is not None else None, i * shard_size))
        else:
            tasks = [(compute, x[i * shard_size:(i + 1) * shard_size], i * shard_size) for i in todo]
            for j, out in ex.map_unordered(_remote_shard, tasks):
                save_atomic(paths[todo[j]], out)
                if bar is not None:
                    bar.update(len(tasks[j][1]))
    finally:
        if owned:
            ex.close()
        if bar is not None:
            bar.close()
    parts = [dict(np.load(p)) for p in paths]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
