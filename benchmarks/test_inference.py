"""V_NN (the shipped ``models/ne39``) against Algorithm 1 per NE39 state, same process.

V_NN on 100,000 uniform states of R (seed 42); Algorithm 1 (batched, default settings of the
model's labels) on the first 2,000 of them (its cost per point no longer depends on the
batch size at that size), timed once per module and shared by every variant:

- ``float64`` -- ``model(x)``, the default path: the composite's classifier and regressor in
  one pass over the batches, one feature map for both, the layers in blocks of 8,192 rows
  with one torch thread, on whole batches with more (bit for bit the old path,
  tests/test_inference.py);
- ``float32`` -- ``load_model(folder, dtype="float32")``, the same pass with float32 weights;
- ``per-network`` -- the old path's structure for comparison: two separate calls
  (classifier, regressor), each checking and converting the states, whole 65,536-row batches
  through the layers.

Each records the wall-clock ratio (the target, 10,000x) and, since the machine is shared,
the ratio of CPU seconds (``cpu_ratio``, this process's threads only).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import record, run_benchmark, timed, timed_cpu

from zubov_exp import load_model, load_system, zubov_values
from zubov_exp.models.io import evaluate_nets
from zubov_exp.samplers import sample_box

MODEL = Path(__file__).resolve().parents[1] / "models" / "ne39"


@pytest.fixture(scope="module")
def sizes(small):
    return dict(n=2000, n_alg1=100) if small else dict(n=100_000, n_alg1=2000)


@pytest.fixture(scope="module")
def setup(sizes):
    if not MODEL.is_dir():
        pytest.skip(f"no model at {MODEL}")
    model = load_model(str(MODEL))
    system = load_system("ne39")
    x = sample_box(system.region, sizes["n"], seed=42)
    sub = x[: sizes["n_alg1"]]
    _, wall, cpu = timed_cpu(zubov_values, system, sub, M=getattr(model, "M", None) or 250.0,
                             alpha=getattr(model, "alpha", None), t_max=2000.0)
    return dict(model=model, x=x, n_alg1=len(sub), alg1_s=wall / len(sub),
                alg1_cpu_s=cpu / len(sub))


def _per_network(model, x):
    """Two calls as before: each net on its own, whole batches through the layers."""
    def one(m):
        return evaluate_nets([m.net], m.check_states(x), 65536, 65536)[0]
    v = np.clip(one(model.regressor), 0.0, 1.0)
    return np.where(one(model.classifier) > model.theta, 1.0, v)


@pytest.mark.parametrize("variant", ["float64", "float32", "per-network"])
def test_inference(benchmark, setup, variant):
    model, x = setup["model"], setup["x"]
    if variant == "float32":
        model = load_model(str(MODEL), dtype="float32")
    fn = (lambda: _per_network(model, x)) if variant == "per-network" else (lambda: model(x))
    if variant == "per-network":
        assert np.array_equal(_per_network(model, x[:5000]), model(x[:5000]))
    model(x[:100])  # warm-up
    _, nn_s, nn_cpu = run_benchmark(benchmark, fn, rounds=3, cpu=True)
    record(benchmark, f"V_NN ne39 {variant} N={len(x)}", nn_s / len(x), setup["alg1_s"],
           f"Algorithm 1 batched ({setup['n_alg1']} pts)", target=10_000,
           cpu_ratio=setup["alg1_cpu_s"] / (nn_cpu / len(x)))


def _bare_mlps(nets):
    """The nets' own layers as plain ``torch.nn.Sequential`` MLPs (Linear, activation, ...,
    Linear; the same modules, so the same weights): the arithmetic floor of V_NN."""
    from torch import nn

    acts = {"tanh": nn.Tanh, "relu": nn.ReLU, "softplus": nn.Softplus, "gelu": nn.GELU,
            "silu": nn.SiLU, "elu": nn.ELU}
    mlps = []
    for net in nets:
        if net.cfg.residual:
            pytest.skip("a residual net is no plain Sequential")
        layers = []
        for layer in net.hidden:
            layers += [layer, acts[net.cfg.activation]()]
        mlps.append(nn.Sequential(*layers, net.out).eval())
    return mlps


def test_against_a_bare_mlp(benchmark, setup):
    """Issue 25: ``model(x)`` within 1.3x the time of bare torch MLPs of the same layers on
    the same states. The bare side gets its input ready-made (the feature map's output, a
    float64 tensor) and runs both nets; it is timed on the whole batch and in blocks of
    DEFAULT_BLOCK rows, and the faster counts. ``ratio`` is bare / ours (>= 1 / 1.3)."""
    import torch

    from zubov_exp.models.io import DEFAULT_BLOCK

    model, x = setup["model"], setup["x"]
    nets = model.nets if hasattr(model, "nets") else [model.net]
    mlps = _bare_mlps(nets)
    with torch.inference_mode():
        feats = nets[0].features(torch.as_tensor(x))
        assert all(n.same_features(nets[0]) for n in nets)
        outs = [m(feats).squeeze(-1) for m in mlps]
    parts = model.parts(x) if hasattr(model, "parts") else (model.net(torch.as_tensor(x)),)
    for net, o, p in zip(nets, outs, parts):  # the same layers: the same values to round-off
        assert np.abs(net.squash(o).numpy() - np.asarray(p)).max() <= 1e-12

    def whole():
        with torch.inference_mode():
            return [m(feats) for m in mlps]

    def blocks():
        with torch.inference_mode():
            return [torch.cat([m(feats[i:i + DEFAULT_BLOCK])
                               for i in range(0, feats.shape[0], DEFAULT_BLOCK)]) for m in mlps]

    model(x[:100])
    whole(), blocks()  # warm-up
    bare = {"whole": [], "blocks": []}
    for _ in range(3):  # interleaved, so that a change of the machine's pace hits both sides
        for name, fn in (("whole", whole), ("blocks", blocks)):
            bare[name].append(timed(fn)[1])
    _, ours_s = run_benchmark(benchmark, lambda: model(x), rounds=3)
    best = min(min(v) for v in bare.values())
    record(benchmark, f"V_NN ne39 vs bare MLP N={len(x)}", ours_s / len(x), best / len(x),
           "bare torch MLPs of the same layers on ready features (faster of whole batch / "
           "blocks)", bare_whole_s=min(bare["whole"]), bare_blocks_s=min(bare["blocks"]),
           slowdown=ours_s / best, target_slowdown=1.3)
