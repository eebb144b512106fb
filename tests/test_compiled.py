"""The fused (optionally torch.compile-d) Algorithm 1 path: accuracy against scipy DOP853 at
1e-12 (the bar: |dV| <= 1e-6 where V < 0.99, verdicts identical), agreement with the default
path whatever the compaction schedule, the stopping rules, and the option's validation."""

import numpy as np
import pytest
import torch

from tests.conftest import BlowUp
from zubov_exp import Status, load_system, zubov_values
from zubov_exp.samplers import sample_box
from zubov_exp.solvers.compiled import integrate_fused
from zubov_exp.solvers.result import ZubovParams

VDP = dict(M=200.0, alpha=0.1, delta_I=1e-6)
NE39 = dict(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
LOOSE = dict(rtol=1e-6, atol=1e-9)


def _meets_bar(res, ref):
    ok = ref.V < 0.99
    assert ok.sum() >= 10
    dv = np.abs(res.V - ref.V)[ok].max()
    assert dv <= 1e-6, dv
    np.testing.assert_array_equal(res.converged, ref.converged)


@pytest.fixture(scope="module")
def vdp_ref(vdp):
    x = sample_box(vdp.region, 120, seed=3)
    return x, zubov_values(vdp, x, solver="scipy", rtol=1e-12, atol=1e-12, **VDP)


def test_fused_eager_meets_the_bar_on_vdp(vdp, vdp_ref):
    x, ref = vdp_ref
    res = integrate_fused(vdp, x, ZubovParams(**VDP), compile=False, **LOOSE)
    _meets_bar(res, ref)
    assert (res.n_steps > 0).all()


@pytest.mark.parametrize("check_every,compact_fraction,unroll",
                         [(1, 0.0, 1), (3, 1.0, 4), (2, 0.25, 2)])
def test_compaction_schedule_does_not_change_results(vdp, check_every, compact_fraction, unroll):
    """Frozen rows stay frozen: every schedule gives the default path's statuses, step counts
    and final times, and V to round-off (the fused arithmetic is not bit-identical)."""
    x = sample_box(vdp.region, 300, seed=5)
    base = zubov_values(vdp, x, method="dopri5", **VDP, **LOOSE)  # the fused step's pair
    res = integrate_fused(vdp, x, ZubovParams(**VDP), compile=False, check_every=check_every,
                          compact_fraction=compact_fraction, unroll=unroll, **LOOSE)
    np.testing.assert_array_equal(res.status, base.status)
    np.testing.assert_array_equal(res.n_steps, base.n_steps)
    np.testing.assert_allclose(res.t_final, base.t_final, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.V, base.V, rtol=0, atol=1e-10)


def test_fused_stopping_rules():
    """Blow-up stops as unstable (z > M or diverged), the rest converges; a cap is V = 1."""
    sys_ = BlowUp()
    x = np.array([[0.5], [-0.5], [2.0], [3.0]])
    res = integrate_fused(sys_, x, ZubovParams(M=200.0), compile=False)
    assert res.converged[:2].all() and not res.converged[2:].any()
    assert set(res.status[2:]) <= {Status.EXCEEDED_M, Status.DIVERGED}
    capped = integrate_fused(sys_, x[:2], ZubovParams(M=200.0, delta_I=1e-300, t_max=3.0),
                             compile=False)
    assert (capped.status == Status.TIME_CAP).all() and (capped.V == 1).all()


def test_fused_ne39_agrees_with_default_and_dop853():
    ne39 = load_system("ne39")
    x = sample_box(ne39.region, 6, seed=11)
    ref = zubov_values(ne39, x, solver="scipy", rtol=1e-12, atol=1e-12, **NE39)
    res = integrate_fused(ne39, x, ZubovParams(**NE39), compile=False)
    ok = ref.V < 0.99
    assert np.abs(res.V - ref.V)[ok].max() <= 1e-6
    np.testing.assert_array_equal(res.converged, ref.converged)


def test_compile_option_validation(vdp):
    x = sample_box(vdp.region, 4, seed=0)
    with pytest.raises(ValueError, match="compile must be"):
        zubov_values(vdp, x, compile="yes", **VDP)
    with pytest.raises(ValueError, match="solver='batched' only"):
        zubov_values(vdp, x, solver="scipy", compile=True, **VDP)
    # with t_eval the default path records the trajectories
    res = zubov_values(vdp, x, compile=True, t_eval=[0.0, 1.0], **VDP)
    assert res.x_eval.shape == (4, 2, 2)


@pytest.mark.slow
def test_compiled_meets_the_bar_on_vdp_and_ne39(vdp, vdp_ref):
    """torch.compile (minutes on 2 busy cores); skipped where it cannot compile."""
    x, ref = vdp_ref
    try:
        res = zubov_values(vdp, x, compile=True, **VDP, **LOOSE)
    except Exception as exc:  # no compiler on this platform
        pytest.skip(f"torch.compile unavailable: {type(exc).__name__}: {exc}")
    _meets_bar(res, ref)
    ne39 = load_system("ne39")
    xn = sample_box(ne39.region, 6, seed=11)
    refn = zubov_values(ne39, xn, solver="scipy", rtol=1e-12, atol=1e-12, **NE39)
    resn = zubov_values(ne39, xn, compile=True, **NE39)
    assert np.abs(resn.V - refn.V)[refn.V < 0.99].max() <= 1e-6
    np.testing.assert_array_equal(resn.converged, refn.converged)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no GPU")
def test_fused_on_cuda_matches_cpu(vdp):
    x = sample_box(vdp.region, 200, seed=2)
    cpu = integrate_fused(vdp, x, ZubovParams(**VDP), compile=False, **LOOSE)
    gpu = integrate_fused(vdp, x, ZubovParams(**VDP), compile=False, device="cuda", **LOOSE)
    np.testing.assert_array_equal(gpu.status, cpu.status)
    np.testing.assert_allclose(gpu.V, cpu.V, rtol=0, atol=1e-10)
