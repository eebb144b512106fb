"""Where a batched ``nn`` CCT search spends its time (issue 12).

``OMP_NUM_THREADS=1 .venv/bin/python benchmarks/profile_cct.py [--model models/ne39_transient]
[--repeats 20]``: the ten no-trip cases of ne39_cct in one ``critical_clearing_times`` call,
``repeats`` times after one warm-up, with the wall time of three parts summed by wrapping
them: the fault-on march (``FaultOnMarch.advance``), the verdicts (``predict_doa``) and the
dense-output reads (``FaultOnMarch.states_flat``). Prints the mean batch time and each
part's share.
"""

from __future__ import annotations

import argparse
import json
import time

import torch

import zubov_exp as zx
from zubov_exp.models.composite import CompositeModel
from zubov_exp.transient import faults


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="models/ne39_transient")
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    torch.set_num_threads(1)
    system, model = zx.load_system("ne39"), zx.load_model(args.model)
    cases = [(b, None) for b in range(30, 40)]
    spent = {"fault-on march": 0.0, "predict_doa": 0.0, "dense-output reads": 0.0}

    def timed(owner, name, key):
        inner = getattr(owner, name)

        def wrapper(*a, **kw):
            t0 = time.perf_counter()
            try:
                return inner(*a, **kw)
            finally:
                spent[key] += time.perf_counter() - t0
        setattr(owner, name, wrapper)

    timed(faults.FaultOnMarch, "advance", "fault-on march")
    timed(CompositeModel, "predict_doa", "predict_doa")
    timed(faults.FaultOnMarch, "states_flat", "dense-output reads")
    zx.critical_clearing_times(system, cases, method="nn", model=model)  # warm-up
    spent.update({k: 0.0 for k in spent})
    total = 0.0
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        zx.critical_clearing_times(system, cases, method="nn", model=model)
        total += time.perf_counter() - t0
    out = {"batch_ms": total / args.repeats * 1e3, "per_cct_ms": total / args.repeats / len(cases) * 1e3,
           **{f"share {k}": v / total for k, v in spent.items()}}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
