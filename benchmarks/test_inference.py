"""V_NN (the shipped ``models/ne39``) against Algorithm 1 per NE39 state, same process.

V_NN on 100,000 uniform states of R (seed 42); Algorithm 1 (batched, default settings of the
model's labels) on the first 2,000 of them (its cost per point no longer depends on the
batch size at that size). Target: V_NN at least 10,000x faster per state.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import record, run_benchmark, timed

from zubov_exp import load_model, load_system, zubov_values
from zubov_exp.samplers import sample_box

MODEL = Path(__file__).resolve().parents[1] / "models" / "ne39"


@pytest.fixture(scope="module")
def sizes(small):
    return dict(n=2000, n_alg1=100) if small else dict(n=100_000, n_alg1=2000)


def test_inference(benchmark, sizes):
    if not MODEL.is_dir():
        pytest.skip(f"no model at {MODEL}")
    model = load_model(str(MODEL))
    system = load_system("ne39")
    x = sample_box(system.region, sizes["n"], seed=42)
    sub = x[: sizes["n_alg1"]]
    _, alg1_s = timed(zubov_values, system, sub, M=getattr(model, "M", None) or 250.0,
                      alpha=getattr(model, "alpha", None), t_max=2000.0)
    model(x[:100])  # warm-up
    _, nn_s = run_benchmark(benchmark, lambda: model(x), rounds=5)
    record(benchmark, f"V_NN ne39 N={len(x)}", nn_s / len(x), alg1_s / len(sub),
           f"Algorithm 1 batched ({len(sub)} pts)", target=10_000)
