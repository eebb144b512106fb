"""Is a short integration a cheaper verdict than Algorithm 1? (It is, but not by much.)

``python -m zubov_exp.studies.short_horizon`` (stage ``study_short_horizon``) integrates the
validation set's 6,000
uniform samples for 8 s, records z(t) at t = 0.25 ... 8 s, and prints how well z(t) alone
separates the V = 1 samples (ROC AUC), with the cost per state of that integration. Compare
Algorithm 1 (``benchmarks/bench_inference.py``: 4.4e-3 s per state) and V_NN (4.4e-6 s per
state). Writes ``paper_figures/metrics/studies/short_horizon.json``.
"""

from __future__ import annotations

import time

import numpy as np

from zubov_exp.solvers import zubov_values
from zubov_exp.studies.common import SYSTEM, load_sets, parser, roc_auc, uniform_samples, write_result
from zubov_exp.systems import load_system

TIMES = np.array([0.25, 0.5, 1.0, 2.0, 4.0, 8.0])


def main(argv: list[str] | None = None) -> dict:
    args = parser(__doc__).parse_args(argv)
    va, = load_sets(args, "val")
    x, unstable = uniform_samples(va)
    t0 = time.perf_counter()
    res = zubov_values(load_system(SYSTEM), x, M=1e12, t_max=TIMES[-1], dT=TIMES[-1], t_eval=TIMES)
    seconds = time.perf_counter() - t0
    if not np.all(np.isfinite(res.z_eval)):
        raise RuntimeError("some samples stopped before the last recording time")
    out = {"n": int(len(x)), "seconds": seconds, "seconds_per_state": seconds / len(x),
           "auc_of_z": {f"{t:g}": roc_auc(res.z_eval[unstable, k], res.z_eval[~unstable, k])
                        for k, t in enumerate(TIMES)}}
    write_result(args, "short_horizon", out)
    return out


if __name__ == "__main__":
    main()
