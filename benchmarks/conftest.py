"""Shared pieces of the speed benchmarks (pytest-benchmark; run by ``make bench``).

Each benchmark times one of our solvers with pytest-benchmark and compares it against a
baseline timed in the same process on the same points (a session fixture), recording the
ratio in ``benchmark.extra_info``; the ratios are printed as one table at the end.
``--bench-small`` (or ``ZX_BENCH_SMALL=1``) shrinks every size for a quick smoke run.
"""

from __future__ import annotations

import os
import time

import pytest
import torch

RATIOS: list[dict] = []


def pytest_addoption(parser):
    parser.addoption("--bench-small", action="store_true", default=False,
                     help="small sizes (smoke run; the ratios are not meaningful)")


@pytest.fixture(scope="session")
def small(request) -> bool:
    return bool(request.config.getoption("--bench-small") or os.environ.get("ZX_BENCH_SMALL"))


def timed(fn, *args, **kw):
    """``(fn(*args, **kw), seconds)`` for a baseline that runs once."""
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0


def timed_cpu(fn, *args, **kw):
    """``(fn(*args, **kw), wall seconds, CPU seconds of this process)``: on a shared machine
    the CPU time (all threads) is what the work cost, the wall time also what others took."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0, time.process_time() - c0


def run_benchmark(benchmark, fn, *, rounds: int = 1, cpu: bool = False):
    """Time ``fn`` with pytest-benchmark (``rounds`` rounds, one call each); returns
    ``(last result, best seconds)``, with ``cpu=True`` ``(last result, best seconds, best CPU
    seconds)``. The best round is measured by us as well, so the ratio is there even with
    ``--benchmark-disable``."""
    best = [float("inf"), float("inf")]
    out = [None]

    def wrapped():
        t0, c0 = time.perf_counter(), time.process_time()
        out[0] = fn()
        best[0] = min(best[0], time.perf_counter() - t0)
        best[1] = min(best[1], time.process_time() - c0)

    benchmark.pedantic(wrapped, rounds=rounds, iterations=1, warmup_rounds=0)
    return (out[0], best[0], best[1]) if cpu else (out[0], best[0])


def accuracy(res, ref, rows=None) -> dict:
    """The accuracy bar's two numbers against the DOP853 1e-12 reference on the same points:
    max |dV| where the reference V < 0.99, and whether every stable/unstable verdict agrees
    (``rows``: the reference's rows of ``res``)."""
    V, stable = (res.V, res.converged) if rows is None else (res.V[rows], res.converged[rows])
    ok = ref.V < 0.99
    dv = float(abs(V - ref.V)[ok].max()) if ok.any() else 0.0
    return dict(max_dV=dv, verdicts_agree=bool((stable == ref.converged).all()))


def compile_or_skip(fn):
    """Run the first (compiling) call; skip the benchmark where torch.compile cannot work."""
    try:
        return timed(fn)[1]
    except Exception as exc:  # no C++ compiler, unsupported platform, ...
        pytest.skip(f"torch.compile unavailable: {type(exc).__name__}: {exc}")


def record(benchmark, name: str, ours_s: float, base_s: float, baseline: str, **info):
    """Store ``ratio = baseline seconds / our seconds`` (both per point) for the end table."""
    ratio = base_s / ours_s
    row = dict(name=name, ours_s_per_point=ours_s, baseline=baseline,
               baseline_s_per_point=base_s, ratio=ratio, torch_threads=torch.get_num_threads(),
               **info)
    benchmark.extra_info.update(row)
    RATIOS.append(row)
    return ratio


def pytest_terminal_summary(terminalreporter):
    if not RATIOS:
        return
    tr = terminalreporter
    tr.section("ratios (baseline time / ours, same process, same points)")
    tr.write_line(f"{'benchmark':46s} {'ours s/pt':>10s} {'baseline s/pt':>13s} {'ratio':>8s}  "
                  "baseline / notes")
    for r in RATIOS:
        notes = ", ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}"
                          for k, v in r.items() if k not in
                          ("name", "ours_s_per_point", "baseline", "baseline_s_per_point", "ratio"))
        tr.write_line(f"{r['name']:46s} {r['ours_s_per_point']:10.3g} "
                      f"{r['baseline_s_per_point']:13.3g} {r['ratio']:8.1f}  "
                      f"{r['baseline']}; {notes}")
