"""The compiled per-sample kernel (zubov_exp.solvers.kernel): every status on systems with
exact answers, the same statuses as the torch path and the scipy reference, vdp and NE39
against scipy DOP853 at 1e-12, and which path ``zubov_values`` picks by default.

The toy systems share one numba right-hand side (a selector in ``params``) and one event
(never firing unless asked), so that the kernel compiles once for all of them (cached on
disk after the first run of a checkout)."""

import numpy as np
import pytest
from numba import njit

from tests.conftest import BlowUp, Center, SpiralSink
from zubov_exp import Status, load_system, zubov_values
from zubov_exp.samplers import sample_box
from zubov_exp.systems.base import NumbaRhs


@njit(cache=True)
def _toy_rhs(y, p, out, work):  # pragma: no cover - compiled
    kind = p[0]
    if kind == 0.0:  # spiral, w = p[1]
        out[0] = -y[0] + p[1] * y[1]
        out[1] = -p[1] * y[0] - y[1]
        out[2] = y[0] * y[0] + y[1] * y[1]
    elif kind == 1.0:  # center
        out[0] = y[1]
        out[1] = -y[0]
        out[2] = y[0] * y[0] + y[1] * y[1]
    elif kind == 4.0:  # cusp
        out[0] = 1.0 / (1.0 - y[0])
        out[1] = y[0] * y[0]
    else:  # blow-up x' = x^2 - x; kind 3: NaN beyond x = 2
        out[0] = y[0] * y[0] - y[0] + (0.0 * np.log(2.0 - y[0]) if kind == 3.0 else 0.0)
        out[1] = y[0] * y[0]


@njit(cache=True)
def _toy_event(y, p):  # pragma: no cover - compiled
    return abs(y[0]) > p[2]


def _hooked(cls, kind, extra=0.0, slip=np.inf):
    class Hooked(cls):
        def numba_rhs(self):
            return NumbaRhs(fn=_toy_rhs, params=(float(kind), float(extra), float(slip)),
                            event=_toy_event)

        def unstable_event(self):
            if not np.isfinite(slip):
                return None
            return lambda x: abs(x[..., 0]) > slip

    return Hooked


class NaNBeyond(BlowUp):
    def f(self, x):
        out = x * x - x
        return out + 0.0 * np.log(2.0 - x) if isinstance(x, np.ndarray) else \
            out + 0.0 * (2.0 - x).log()


class Cusp(BlowUp):
    """x' = 1 / (1 - x) from 0: x = 1 - sqrt(1 - 2 t) reaches 1 at t = 1/2 with x' -> inf,
    x and z staying bounded: the step collapses with f finite (STEP_FAILED)."""

    def f(self, x):
        return 1.0 / (1.0 - x)


SOLVERS = ["compiled", "batched", "scipy"]
#: (system, x0, kwargs, expected statuses): every status, on systems with exact answers
STATUS_CASES = {
    "converged": (_hooked(SpiralSink, 0, 2.0)(), [[1.0, 0.5]], dict(M=200), [Status.CONVERGED]),
    "blow-up diverges": (_hooked(BlowUp, 2)(), [[0.5], [2.0], [2.5]], dict(M=1e12, x_max=1e3),
                         [Status.CONVERGED, Status.DIVERGED, Status.DIVERGED]),
    "blow-up exceeds M": (_hooked(BlowUp, 2)(), [[0.5], [2.0], [2.5]], dict(M=50),
                          [Status.CONVERGED, Status.EXCEEDED_M, Status.EXCEEDED_M]),
    "time cap": (_hooked(Center, 1)(), [[0.5, 0.0]], dict(M=1e6, t_max=20.0), [Status.TIME_CAP]),
    "not finite": (_hooked(NaNBeyond, 3)(), [[1.5], [0.5]], dict(M=1e12),
                   [Status.DIVERGED, Status.CONVERGED]),
    "pole slip": (_hooked(Center, 1, 0.0, 0.8)(), [[0.5, 0.0], [1.0, 0.0]], dict(M=1e6, t_max=20.0),
                  [Status.TIME_CAP, Status.POLE_SLIP]),
    "step failed": (_hooked(Cusp, 4)(), [[0.0]], dict(M=1e6), [Status.STEP_FAILED]),
}


@pytest.mark.parametrize("case", list(STATUS_CASES))
def test_every_status_is_reached_by_every_integrator(case):
    system, x0, kw, want = STATUS_CASES[case]
    for solver in SOLVERS:
        res = zubov_values(system, np.array(x0), solver=solver, **kw)
        assert res.status.tolist() == [int(s) for s in want], (solver, res.status)


def test_spiral_integral_is_exact_and_equals_the_torch_path():
    s = _hooked(SpiralSink, 0, 2.0)()
    x0 = sample_box(s.region, 64, seed=1)
    res = zubov_values(s, x0, M=200, solver="compiled", method="dopri5")  # the torch default
    assert res.solver.startswith("compiled") and res.converged.all()
    tail = 0.5 * (x0 ** 2).sum(1) - res.I  # the stop leaves a tail W(T)/2 < delta_I/2
    assert tail.min() > -1e-8 and tail.max() < 0.5e-6 + 1e-8
    tb = zubov_values(s, x0, M=200, solver="batched")
    np.testing.assert_allclose(res.I, tb.I, rtol=0, atol=1e-9)  # same pair, round-off apart
    np.testing.assert_array_equal(res.n_steps, tb.n_steps)


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["auto", "batched"])
def test_vdp_matches_the_dop853_reference(vdp, solver):
    """vdp, the default path (the kernel) and the torch path: |dV| <= 1e-6 against DOP853 at
    1e-12 on >= 100 points with V < 0.99, identical verdicts on those and 30 others (the
    default path's quick version: tests/test_solvers.py)."""
    x0 = sample_box(vdp.region, 600, seed=11)
    fast = zubov_values(vdp, x0, M=200, alpha=0.1, solver=solver)
    assert fast.solver.startswith("compiled" if solver == "auto" else "batched")
    pick = np.nonzero(fast.V < 0.99)[0][:110]
    rows = np.concatenate([pick, np.nonzero(fast.V >= 0.99)[0][:30]])
    assert pick.size >= 100
    ref = zubov_values(vdp, x0[rows], M=200, alpha=0.1, solver="scipy")
    assert np.abs(fast.V[rows] - ref.V)[: pick.size].max() <= 1e-6
    np.testing.assert_array_equal(fast.status[rows], ref.status)


def test_default_picks_the_kernel_only_where_it_applies(vdp, spiral):
    x0 = sample_box(vdp.region, 8, seed=2)
    assert zubov_values(vdp, x0, M=200).solver.startswith("compiled")
    assert zubov_values(vdp, x0, M=200, solver="auto").solver.startswith("compiled")
    assert zubov_values(vdp, x0, M=200, t_eval=[0.0, 1.0]).solver.startswith("compiled")
    assert zubov_values(spiral, x0, M=200).solver.startswith("batched")  # no numba_rhs
    assert zubov_values(vdp, x0, M=200, solver="batched").solver.startswith("batched")


def test_compiled_refuses_what_it_cannot_do(vdp, spiral):
    x0 = np.zeros((1, 2))
    with pytest.raises(ValueError, match="device='cuda'"):
        zubov_values(vdp, x0, M=200, solver="compiled", device="cuda")
    with pytest.raises(ValueError, match="no numba right-hand side"):
        zubov_values(spiral, x0, M=200, solver="compiled")
    with pytest.raises(ValueError, match="method='dop853'"):  # the fused step has one estimate
        zubov_values(vdp, x0, M=200, solver="batched", method="dop853", compile=True)
    from zubov_exp.solvers.compiled import integrate_fused
    from zubov_exp.solvers.result import ZubovParams

    with pytest.raises(ValueError, match="method='dop853'"):  # called directly, too
        integrate_fused(vdp, x0, ZubovParams(M=200.0), method="dop853", compile=False)


def test_progress_counts_every_sample_once(vdp):
    seen = []
    x0 = sample_box(vdp.region, 100, seed=4)
    res = zubov_values(vdp, x0, M=200, progress=seen.append)
    assert sum(seen) == 100 and len(seen) > 1
    np.testing.assert_array_equal(res.status, zubov_values(vdp, x0, M=200).status)


@pytest.mark.parametrize("grid", ["ne39", "wecc"])
def test_swing_hook_is_the_grids_f_w_and_pole_slip(grid):
    """The numba hook against the system's own (numpy) f and W: NE39's 10 machines take the
    per-machine sums, WECC's 29 the column-wise ones (swing_numba.COLUMNWISE_FROM)."""
    from zubov_exp.systems import ne39, swing_numba

    assert swing_numba.OMEGA0 == ne39.OMEGA0
    rng = np.random.default_rng(0)
    for stab in ("resync", "no_slip"):
        s = load_system(grid, stability=stab)
        m = s.dim // 2
        assert (m >= swing_numba.COLUMNWISE_FROM) == (grid == "wecc")
        hook = s.numba_rhs()
        reach = np.where(np.arange(30) % 2, 12.0, 2.0)[:, None]  # angles: half slip, half not
        x = s.equilibrium + rng.uniform(-1, 1, (30, s.dim)) * np.tile([1.5, 1.0], m)
        x[:, 1::2] = s.equilibrium[1::2] + rng.uniform(-1, 1, (30, m)) * reach
        F, W = s.f_and_W(x)
        out, work = np.empty(s.dim + 1), np.empty(hook.work)
        for k in range(len(x)):
            hook.fn(x[k], hook.params, out, work)
            np.testing.assert_allclose(out[:-1], F[k], rtol=1e-12, atol=1e-9)
            np.testing.assert_allclose(out[-1], W[k], rtol=1e-11, atol=1e-12)
        if stab == "no_slip":
            slip = s.unstable_event()(x)
            assert 0 < slip.sum() < len(x)
            assert [hook.event(xk, hook.params) for xk in x] == slip.tolist()
        else:
            assert hook.event is None and s.unstable_event() is None


@pytest.mark.slow
@pytest.mark.parametrize("stability", ["resync", "no_slip"])
def test_ne39_kernel_matches_the_dop853_reference(stability):
    """NE39 at paper settings: |dV| <= 1e-5 against scipy DOP853 at 1e-12, identical verdicts."""
    s = load_system("ne39", stability=stability)
    x0 = sample_box(s.region, 40, seed=5)
    kw = dict(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
    fast = zubov_values(s, x0, **kw)
    assert fast.solver.startswith("compiled")
    ref = zubov_values(s, x0, **kw, solver="scipy")
    m = ref.V < 0.99
    assert m.sum() >= 5 and (~m).sum() >= 5
    assert np.abs(fast.V - ref.V)[m].max() <= 1e-5
    np.testing.assert_array_equal(fast.status, ref.status)


def test_default_picks_the_kernel_for_a_system_from_equations(tmp_path):
    """An ExpressionSystem has numba_rhs (generated from its equations), so the default path
    is the kernel, with t_eval too; solver='batched' takes the torch path."""
    from zubov_exp.systems import ExpressionSystem

    s = ExpressionSystem(states=["a", "b"], params={"mu": 1.0},
                         f=["-b", "a - mu*(1 - a**2)*b"], equilibrium=[0.0, 0.0],
                         region={"low": [-3, -3], "high": [3, 3]})
    assert s.numba_rhs() is not None
    x0 = sample_box(s.region, 8, seed=2)
    assert zubov_values(s, x0, M=200).solver.startswith("compiled")
    assert zubov_values(s, x0, M=200, t_eval=[0.0, 1.0]).solver.startswith("compiled")
    assert zubov_values(s, x0, M=200, solver="batched").solver.startswith("batched")


def test_dop853_in_the_kernel_equals_the_torch_path_and_the_exact_integral():
    """The 8(5,3) pair with its two error estimates: kernel and torch path step alike
    (same accepted steps, I to round-off), the spiral's integral is exact to the stop's
    tail, and it takes fewer steps than dopri5 at the same tolerances."""
    s = _hooked(SpiralSink, 0, 2.0)()
    x0 = sample_box(s.region, 64, seed=1)
    res = zubov_values(s, x0, M=200, solver="compiled", method="dop853")
    assert res.solver == "compiled-dop853" and res.converged.all()
    tail = 0.5 * (x0 ** 2).sum(1) - res.I
    assert tail.min() > -1e-8 and tail.max() < 0.5e-6 + 1e-8
    tb = zubov_values(s, x0, M=200, solver="batched", method="dop853")
    np.testing.assert_allclose(res.I, tb.I, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(res.n_steps, tb.n_steps)
    d5 = zubov_values(s, x0, M=200, solver="compiled", method="dopri5")
    assert res.n_steps.mean() < 0.7 * d5.n_steps.mean()


@pytest.mark.parametrize("method", ["dop853", "dopri5"])
def test_kernel_records_trajectories_at_t_eval(method):
    """``t_eval`` in the kernel: on the spiral sink the recorded (x, z) equal the exact
    solution x(t) = e^-t R(wt) x0, z(t) = |x0|^2 (1 - e^-2t) / 2 to the tolerances' error
    (rtol 1e-8: a bar of 1e-7); NaN after a sample stopped; and the torch path's recorder
    gives the same steps and values to round-off (a few ulps of the states, 1e-12)."""
    s = _hooked(SpiralSink, 0, 2.0)()
    x0 = sample_box(s.region, 16, seed=3)
    te = np.concatenate([[0.0], np.linspace(0.05, 5.0, 60), [500.0]])  # the last: after the stop
    res = zubov_values(s, x0, M=200, solver="compiled", method=method, t_eval=te)
    assert res.solver == f"compiled-{method}" and res.x_eval.shape == (16, te.size, 2)
    live = te <= res.t_final.min()
    assert live.sum() >= 40 and np.isnan(res.x_eval[:, -1]).all() and np.isnan(res.z_eval[:, -1]).all()
    t = te[live]
    c, sn, decay = np.cos(2.0 * t), np.sin(2.0 * t), np.exp(-t)
    exact = decay[None, :, None] * np.stack([c * x0[:, :1] + sn * x0[:, 1:],
                                             -sn * x0[:, :1] + c * x0[:, 1:]], -1)
    np.testing.assert_allclose(res.x_eval[:, live], exact, rtol=0, atol=1e-7)
    z_exact = 0.5 * (x0 ** 2).sum(1)[:, None] * (1.0 - np.exp(-2.0 * t))[None]
    np.testing.assert_allclose(res.z_eval[:, live], z_exact, rtol=0, atol=1e-7)
    tb = zubov_values(s, x0, M=200, solver="batched", method=method, t_eval=te)
    np.testing.assert_array_equal(res.n_steps, tb.n_steps)
    np.testing.assert_array_equal(np.isnan(res.x_eval), np.isnan(tb.x_eval))
    np.testing.assert_allclose(res.x_eval[:, live], tb.x_eval[:, live], rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.V, tb.V, rtol=0, atol=1e-12)


def test_dop853_reaches_every_status():
    for case, (system, x0, kw, want) in STATUS_CASES.items():
        res = zubov_values(system, np.array(x0), solver="compiled", method="dop853", **kw)
        assert res.status.tolist() == [int(s) for s in want], (case, res.status)


def test_dop853_kernel_meets_the_bar_on_vdp(vdp):
    """vdp with DOP853 in the kernel at the default tolerances: |dV| <= 1e-6 against scipy
    DOP853 at 1e-12 on 20 points with V < 0.99, identical statuses on those and 5 others
    (the default path's larger check: tests/test_solvers.py)."""
    x0 = sample_box(vdp.region, 100, seed=7)
    fast = zubov_values(vdp, x0, M=200, alpha=0.1, solver="compiled", method="dop853")
    rows = np.concatenate([np.nonzero(fast.V < 0.99)[0][:20], np.nonzero(fast.V >= 0.99)[0][:5]])
    assert rows.size == 25
    ref = zubov_values(vdp, x0[rows], M=200, alpha=0.1, solver="scipy")
    assert np.abs(fast.V[rows] - ref.V)[:20].max() <= 1e-6
    np.testing.assert_array_equal(fast.status[rows], ref.status)


@pytest.mark.slow  # a fresh interpreter importing torch and zubov_exp: 4-15 s here
def test_the_kernel_leaves_torch_thread_count_as_it_found_it():
    """Starting numba's OpenMP threads raises the thread count that torch reads (with
    OMP_NUM_THREADS=1: 1 -> numba's count); the kernel restores it, so torch work after
    Algorithm 1 runs on the threads it was given. Once per process, hence a fresh one."""
    import os
    import subprocess
    import sys

    code = ("import torch, numpy as np, zubov_exp as zx\n"
            "before = torch.get_num_threads()\n"
            "zx.zubov_values(zx.load_system('vdp'), np.array([[0.5, 0.5], [1.0, 0.2]]), M=200.0)\n"
            "print(before, torch.get_num_threads())\n")
    env = {**os.environ, "OMP_NUM_THREADS": "1", "NUMBA_NUM_THREADS": "2"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["1", "1"], out


def test_stage_sums_agree_in_both_loop_orders():
    """``_stage_state`` sums one component at a time up to ``SMALL_N`` components and
    component-vectorised above: the same terms in the same order, so the first ``SMALL_N``
    components of a state one longer must come out the same. Held to 2 ulps (what a fused
    multiply-add in one form and not the other could move; on the development CPU they are
    bit-equal), and both to the exactly rounded sum (math.fsum) within 16 ulps of the
    largest term (the sum's own round-off over 13 terms)."""
    import math

    from zubov_exp.solvers.kernel import SMALL_N, _stage_state
    from zubov_exp.solvers.tableau import get_tableau

    A = np.ascontiguousarray(get_tableau("dop853").a)
    s = A.shape[0]
    rng = np.random.default_rng(5)
    n = SMALL_N + 1
    y = rng.normal(size=n)
    K = rng.normal(size=(s, n)) * 10.0 ** rng.integers(-3, 3, size=(s, n))
    h = 0.37
    for r in range(1, s):
        short, long_ = np.empty(n - 1), np.empty(n)
        _stage_state(y[:-1].copy(), np.ascontiguousarray(K[:, :-1]), A, r, h, short)
        _stage_state(y, K, A, r, h, long_)
        np.testing.assert_array_max_ulp(short, long_[:-1], maxulp=2)
        for j in range(n - 1):
            terms = [A[r, q] * K[q, j] for q in range(r)]
            exact = y[j] + h * math.fsum(terms)
            scale = max([abs(y[j])] + [abs(h * t) for t in terms])
            assert abs(long_[j] - exact) <= 16 * np.spacing(scale), (r, j)
