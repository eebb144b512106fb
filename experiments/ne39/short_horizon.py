"""Is a short integration a cheaper verdict than Algorithm 1? (It is, but not by much.)

``python experiments/ne39/short_horizon.py`` (~10 s) integrates the validation set's 6,000
uniform samples for 8 s, records z(t) at t = 0.25 ... 8 s, and prints how well z(t) alone
separates the V = 1 samples (ROC AUC), with the cost per state of that integration. Compare
Algorithm 1 (``benchmarks/bench_inference.py``: 4.4e-3 s per state) and V_NN (4.4e-6 s per
state). Writes ``experiments/ne39/short_horizon.json``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from zubov_exp import load_system
from zubov_exp.solvers import zubov_values

sys.path.insert(0, str(Path(__file__).parent))
from classifier_common import load_sets, roc_auc, write_result  # noqa: E402

TIMES = np.array([0.25, 0.5, 1.0, 2.0, 4.0, 8.0])


def main() -> dict:
    va, = load_sets("val")
    samples = va["kind"] == 0
    x, unstable = va["x"][samples], va["V"][samples] >= 1
    t0 = time.perf_counter()
    res = zubov_values(load_system("ne39"), x, M=1e12, t_max=TIMES[-1], dT=TIMES[-1], t_eval=TIMES)
    seconds = time.perf_counter() - t0
    if not np.all(np.isfinite(res.z_eval)):
        raise RuntimeError("some samples stopped before the last recording time")
    out = {"n": int(len(x)), "seconds": seconds, "seconds_per_state": seconds / len(x),
           "auc_of_z": {f"{t:g}": roc_auc(res.z_eval[unstable, k], res.z_eval[~unstable, k])
                        for k, t in enumerate(TIMES)}}
    write_result("short_horizon.json", out)
    return out


if __name__ == "__main__":
    main()
