"""Algorithm 1 throughput on NE39: serial against Dask with 1 and 2 workers, in one process.

    .venv/bin/python benchmarks/dask_scaling.py            # 240 NE39 states, shards of 20
    .venv/bin/python benchmarks/dask_scaling.py --n 480 --shard 40 --cores 64

Every case integrates the same states with the same shard size (``batch_size``), so the
results are identical (checked) and only the wall time differs. The clusters are started
and warmed (one shard per worker: imports, first torch calls) before their timer starts;
their start-up time is reported apart. Task overhead: the mean round trip of 200 empty tasks
on the 2-worker cluster. Prints the table and the projection of the 5e7-label NE39 study
(``1 + k`` labels per trajectory, ``k = 4``) on ``--cores`` cores from the 1-worker rate and
the measured 2-worker efficiency (at most 1); writes benchmarks/results/dask_scaling.json.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch


def _noop(i):
    return i


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=240, help="NE39 initial states")
    ap.add_argument("--shard", type=int, default=20, help="states per task (batch_size)")
    ap.add_argument("--cores", type=int, default=64, help="cores for the projection")
    ap.add_argument("--labels", type=float, default=5e7, help="labels of the projected study")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "dask_scaling.json"))
    args = ap.parse_args()

    from zubov_exp import load_system, zubov_values
    from zubov_exp.executors import DaskExecutor
    from zubov_exp.samplers import sample_box

    system = load_system("ne39")
    x = sample_box(system.region, args.n, kind="uniform", seed=11)
    kw = dict(M=200.0, batch_size=args.shard)
    rows, ref = [], None

    def record(case, seconds, res, start_s=None, note=""):
        nonlocal ref
        if ref is None:
            ref = res
        same = all(np.array_equal(getattr(ref, k), getattr(res, k)) for k in ("V", "I", "status", "z"))
        rows.append({"case": case, "seconds": seconds, "states_per_s": args.n / seconds,
                     "start_s": start_s, "identical_to_serial": bool(same), "note": note})
        print(f"{case:<28} {seconds:8.1f} s  {args.n / seconds:7.2f} states/s"
              + (f"  (cluster start {start_s:.1f} s)" if start_s is not None else "")
              + ("" if same else "  RESULTS DIFFER"), flush=True)

    zubov_values(system, x[: args.shard], **kw)  # warm this process's torch
    t0 = time.perf_counter()
    res = zubov_values(system, x, **kw)
    record(f"serial ({torch.get_num_threads()} torch threads)", time.perf_counter() - t0, res)

    overhead = None
    for workers in (1, 2):
        t0 = time.perf_counter()
        ex = DaskExecutor(n_workers=workers, threads_per_worker=1)
        ex.client.wait_for_workers(workers)
        zubov_values(system, x[: args.shard * workers], executor=ex, **kw)  # warm every worker
        start_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        res = zubov_values(system, x, executor=ex, **kw)
        record(f"dask {workers} worker(s) x 1 thread", time.perf_counter() - t0, res, start_s)
        if workers == 2:
            t0 = time.perf_counter()
            ex.client.gather(ex.client.map(_noop, range(200), pure=False))
            overhead = (time.perf_counter() - t0) / 200
        ex.close()

    by = {r["case"].split(" (")[0].split(" x")[0]: r for r in rows}
    one, two = by["dask 1 worker(s)"], by["dask 2 worker(s)"]
    speedup = one["seconds"] / two["seconds"]
    efficiency = min(speedup / 2, 1.0)  # above 1 is noise in the 1-worker run, not a gain
    traj = args.labels / 5.0
    hours = traj / (one["states_per_s"] * args.cores * efficiency) / 3600
    summary = {
        "n_states": args.n, "shard": args.shard, "rows": rows,
        "speedup_2_vs_1_worker": speedup, "target_speedup": 1.7,
        "speedup_2_workers_vs_serial": rows[0]["seconds"] / two["seconds"],
        "task_overhead_s": overhead,
        "projection": {"labels": args.labels, "trajectories": traj, "cores": args.cores,
                       "hours": hours, "assumes": "1-worker rate x cores x min(1, measured 2-worker efficiency)"},
    }
    print(f"\n2 workers / 1 worker: {speedup:.2f}x (target >= 1.7x); 2 workers / serial: "
          f"{summary['speedup_2_workers_vs_serial']:.2f}x; task overhead {overhead * 1e3:.1f} ms")
    print(f"projection: {args.labels:.0e} labels = {traj:.0e} trajectories on {args.cores} cores "
          f"~ {hours:.1f} h")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    main()
