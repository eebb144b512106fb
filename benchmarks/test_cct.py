"""Seconds per CCT: ``nn`` (``models/ne39_transient``) against ``time_domain``, same process.

The ten no-trip cases of the ne39_cct study (a bolted fault at each generator bus 30-39,
``tol`` 1 ms on 0.01-2 s). The baseline, ``time_domain`` (scipy DOP853 bisection, the
reference), runs once per module on every case; ``nn`` is timed three ways (best of 9 rounds,
fault-on trajectories included):

- ``batch`` -- the ten CCTs in one :func:`zubov_exp.critical_clearing_times` call (one
  compiled fault-on march call and one ``V_NN`` call per round for all cases);
- ``batch_float32`` -- the same with the model's weights cast to float32
  (``model.astype("float32")``; the feature map stays float64);
- ``single`` -- one :func:`zubov_exp.critical_clearing_time` call per case.

Each records the ratio of seconds per CCT (time domain / nn; the issue's target 1,000x) and
asserts the accuracy bar: ``nn`` within 20 ms of ``time_domain`` in at least 8 of the 10.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import record, run_benchmark, timed_cpu

import zubov_exp as zx

MODEL = Path(__file__).resolve().parents[1] / "models" / "ne39_transient"


@pytest.fixture(scope="module")
def setup(small):
    if not MODEL.is_dir():
        pytest.skip(f"no model at {MODEL}")
    system = zx.load_system("ne39")
    cases = [(b, None) for b in range(30, 40)][: 3 if small else 10]
    td, wall, cpu = timed_cpu(zx.critical_clearing_times, system, cases)
    return dict(system=system, cases=cases, model=zx.load_model(str(MODEL)), td=td,
                td_s=wall / len(cases), td_cpu_s=cpu / len(cases))


def _within(res, td, limit=20e-3) -> int:
    return sum(abs(a.cct - b.cct) <= limit for a, b in zip(res, td)
               if a.status == b.status == "ok")


@pytest.mark.parametrize("variant", ["batch", "batch_float32", "single"])
def test_cct_nn(benchmark, setup, variant):
    system, cases, model = setup["system"], setup["cases"], setup["model"]
    if variant == "batch_float32":
        model = model.astype("float32")
    if variant == "single":
        def fn():
            return [zx.critical_clearing_time(system, b, line, method="nn", model=model)
                    for b, line in cases]
    else:
        def fn():
            return zx.critical_clearing_times(system, cases, method="nn", model=model)
    fn()  # warm-up (torch's first calls)
    res, wall, cpu = run_benchmark(benchmark, fn, rounds=9, cpu=True)
    n = len(cases)
    per = wall / n
    ok = _within(res, setup["td"])
    assert ok >= 0.8 * n, [(a.cct, b.cct) for a, b in zip(res, setup["td"])]
    record(benchmark, f"CCT nn ne39 {variant} ({n} cases)", per, setup["td_s"],
           "time_domain (scipy DOP853 bisection)", target=1000, within_20ms=ok,
           max_err_ms=float(np.max([abs(a.cct - b.cct) for a, b in zip(res, setup["td"])]) * 1e3),
           cpu_ratio=setup["td_cpu_s"] / (cpu / n))
