"""Algorithm 1: exact solutions, the scipy DOP853 reference, the exact vdp limit cycle,
stopping rules and bad input."""

import re

import numpy as np
import pytest

from tests.conftest import BlowUp, Center
from zubov_exp import Status, load_system, zubov_values
from zubov_exp.analysis import inside_curve, polyline_distance
from zubov_exp.samplers import grid_2d, sample_box


@pytest.mark.parametrize("solver", ["batched", "scipy"])
def test_exact_integral_linear_spiral(spiral, solver):
    x0 = sample_box(spiral.region, 64 if solver == "batched" else 16, seed=1)
    d_I = 1e-6
    res = zubov_values(spiral, x0, M=200, delta_I=d_I, solver=solver)
    assert res.converged.all()
    exact = 0.5 * (x0 ** 2).sum(1)  # I = |x0|^2 / 2; the stop leaves a tail W(T)/2 < d_I/2
    tail = exact - res.I
    assert tail.min() > -1e-8 and tail.max() < d_I / 2 + 1e-8, (tail.min(), tail.max())
    np.testing.assert_allclose(res.V, np.tanh(0.1 * res.I))


def test_trajectory_at_requested_times_is_exact(spiral):
    x0 = np.array([[1.0, 0.5], [-1.5, 1.0]])
    te = np.array([0.0, 0.3, 1.0, 2.5, 7.0])
    res = zubov_values(spiral, x0, M=200, t_eval=te)
    w = spiral.w
    for i, (a, b) in enumerate(x0):
        ex = np.exp(-te)[:, None] * np.column_stack(
            [a * np.cos(w * te) + b * np.sin(w * te), -a * np.sin(w * te) + b * np.cos(w * te)])
        np.testing.assert_allclose(res.x_eval[i], ex, atol=1e-7)
        z_exact = 0.5 * (a * a + b * b) * (1 - np.exp(-2 * te))
        np.testing.assert_allclose(res.z_eval[i], z_exact, atol=1e-7)


def test_default_matches_dop853_reference(vdp):
    """>= 200 random points with V < 0.99: |V_default - V_DOP853(1e-12)| <= 1e-6 (the default
    on vdp is the compiled kernel; the torch path's check: tests/test_kernel.py, slow)."""
    x0 = sample_box(vdp.region, 1200, seed=7)
    fast = zubov_values(vdp, x0, M=200, alpha=0.1)
    assert fast.solver.startswith("compiled")
    pick = np.nonzero(fast.V < 0.99)[0][:220]
    assert pick.size >= 200
    others = np.nonzero(fast.V >= 0.99)[0][:40]
    rows = np.concatenate([pick, others])
    ref = zubov_values(vdp, x0[rows], M=200, alpha=0.1, solver="scipy", rtol=1e-12, atol=1e-12)
    diff = np.abs(fast.V[rows] - ref.V)
    print(f"max |dV| on {pick.size} points with V < 0.99: {diff[: pick.size].max():.3e}")
    assert diff[: pick.size].max() <= 1e-6
    np.testing.assert_array_equal(fast.status[rows], ref.status)


def test_limit_cycle_is_the_vdp_cycle(vdp, vdp_cycle):
    # Known facts of the mu = 1 van der Pol cycle: amplitude 2.00862, period 6.663287.
    from scipy.integrate import solve_ivp

    assert vdp_cycle[:, 0].max() == pytest.approx(2.00862, abs=1e-4)
    back = solve_ivp(lambda t, y: -vdp.f(y[None])[0], (0, 6.663287), vdp_cycle[0],
                     method="DOP853", rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(back.y[:, -1], vdp_cycle[0], atol=1e-5)


def test_classification_agrees_with_limit_cycle(vdp, vdp_cycle):
    X1, X2, pts = grid_2d(vdp.region, 81)
    res = zubov_values(vdp, pts, M=200, alpha=0.1)
    far = polyline_distance(pts, vdp_cycle) > 0.02
    inside = inside_curve(pts, vdp_cycle)
    assert far.sum() > 0.95 * len(pts)
    assert inside[far].any() and (~inside[far]).any()
    np.testing.assert_array_equal(res.V[far] < 1, inside[far])


def test_polyline_distance_exact_on_square():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    p = np.array([[0.5, 0.5], [2.0, 0.5], [0.5, -0.25]])
    np.testing.assert_allclose(polyline_distance(p, sq), [0.5, 1.0, 0.25])
    np.testing.assert_array_equal(inside_curve(p, sq), [True, False, False])


# --- stopping rules ------------------------------------------------------------------------


@pytest.mark.parametrize("solver", ["batched", "scipy"])
def test_blow_up_stops_as_unstable_and_is_counted(solver):
    s = BlowUp()
    x0 = np.array([[0.5], [2.0], [2.5]])
    res = zubov_values(s, x0, M=1e12, x_max=1e3, solver=solver)
    assert res.status.tolist() == [Status.CONVERGED, Status.DIVERGED, Status.DIVERGED]
    assert res.V[1:].tolist() == [1.0, 1.0] and np.isinf(res.I[1:]).all()
    assert res.summary()["n_diverged"] == 2
    res = zubov_values(s, x0, M=50, solver=solver)
    assert res.status.tolist() == [Status.CONVERGED, Status.EXCEEDED_M, Status.EXCEEDED_M]


@pytest.mark.parametrize("solver", ["batched", "scipy"])
def test_time_cap_never_calls_a_sample_stable(solver):
    res = zubov_values(Center(), np.array([[0.5, 0.0]]), M=1e6, t_max=20.0, solver=solver)
    assert res.status.tolist() == [Status.TIME_CAP]
    assert res.V[0] == 1.0 and not res.converged[0]
    assert res.t_final[0] == pytest.approx(20.0)
    assert res.summary()["n_time_cap"] == 1


def test_non_finite_vector_field_is_diverged():
    class NaNBeyond(BlowUp):
        def f(self, x):
            out = x * x - x
            return out + 0.0 * np.log(2.0 - x) if isinstance(x, np.ndarray) else \
                out + 0.0 * (2.0 - x).log()

    res = zubov_values(NaNBeyond(), np.array([[1.5], [0.5]]), M=1e12)
    assert res.status.tolist() == [Status.DIVERGED, Status.CONVERGED]


def test_batches_give_the_same_answer(vdp):
    x0 = sample_box(vdp.region, 300, seed=3)
    a = zubov_values(vdp, x0, M=200)
    b = zubov_values(vdp, x0, M=200, batch_size=64)
    # rows are independent; only BLAS rounding (different matrix shapes) may differ
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_allclose(a.V, b.V, rtol=0, atol=1e-13)


# --- bad input -------------------------------------------------------------------------------


def test_unknown_system():
    with pytest.raises(ValueError, match=r"unknown system 'vdpp'.*'vdp'"):
        load_system("vdpp")


def test_unknown_system_parameter():
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['muu'\]"):
        load_system("vdp", muu=2.0)
    with pytest.raises(ValueError, match="mu must be a positive"):
        load_system("vdp", mu=-1.0)


@pytest.mark.parametrize("x0, msg", [
    (np.zeros((5, 3)), r"shape \(N, 2\).*got shape \(5, 3\)"),
    (np.zeros(3), r"got shape \(3,\)"),
    (np.zeros((2, 2, 2)), r"got shape \(2, 2, 2\)"),
    (np.array([[0.1, np.nan]]), r"row 0, state 'x2' is nan"),
    (np.array([[0.1, 0.2], [np.inf, 0.0]]), r"row 1, state 'x1' is inf"),
])
def test_bad_states(vdp, x0, msg):
    with pytest.raises(ValueError, match=msg):
        zubov_values(vdp, x0, M=200)


@pytest.mark.parametrize("kw, msg", [
    (dict(M=-1.0), r"M must be a positive finite number, got -1.0"),
    (dict(M=200, alpha=-0.1), r"alpha must be a positive finite number.*-0.1"),
    (dict(M=200, delta_I=0.0), r"delta_I must be a positive finite number, got 0.0"),
    (dict(M=float("nan")), r"M must be a positive finite number, got nan"),
    (dict(M=200, solver="rk4"), r"unknown solver 'rk4'"),
    (dict(M=200, method="euler"), r"unknown Runge-Kutta method 'euler'"),
    (dict(M=200, t_eval=[1.0, 0.5]), r"t_eval must be finite, >= 0 and strictly increasing"),
])
def test_bad_parameters(vdp, kw, msg):
    with pytest.raises(ValueError, match=msg):
        zubov_values(vdp, np.zeros((2, 2)) + 0.1, **kw)


#: the end of a tqdm bar: elapsed<remaining (the ETA) and the rate in points per second
BAR = r"\| *(\d+)/\1 \[\d+:\d\d<\d+:\d\d, +\d+(\.\d+)?pt/s\]"


def test_scipy_progress_shows_rate_and_eta_and_nothing_when_off(spiral, capfd):
    x0 = sample_box(spiral.region, 5, seed=3)
    zubov_values(spiral, x0, M=200, solver="scipy", progress=True)
    err = capfd.readouterr().err
    assert "Algorithm 1 (spiral, scipy)" in err and re.search(BAR, err), err
    assert re.search(BAR, err).group(1) == "5"
    zubov_values(spiral, x0, M=200, solver="scipy", progress=False)
    assert capfd.readouterr() == ("", "")


@pytest.mark.parametrize("progress", ["true", "false"])
def test_the_apps_level_curve_grid_shows_its_progress(app_cfg, capfd, progress):
    """The app's long Algorithm 1 runs (here the level-curve grid, scipy) follow cfg.progress:
    a bar with the rate and the time left, or nothing on stderr."""
    from zubov_exp.app.main import run

    run(app_cfg(f"progress={progress}", "solver=scipy", "stages=[levelcurves]", "levelcurves.n=4",
                "tracking.enabled=false"))
    err = capfd.readouterr().err
    bar = re.search(BAR, err)
    if progress == "true":
        assert "Algorithm 1 [vdp:grid4]" in err and bar and bar.group(1) == "16", err
    else:
        assert "Algorithm 1" not in err and bar is None, err
