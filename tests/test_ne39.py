"""Tests of the New England 39-bus system (classical model) and its fault helper."""

from __future__ import annotations

import re

import numpy as np
import pytest
import torch

from zubov_exp.systems import load_system
from zubov_exp.systems.ne39 import NE39, OMEGA0, PAPER_DELTA0
from zubov_exp.systems.ne39_fault import simulate_fault

#: The paper quotes delta0 to 4 decimals: rounding moves an angle difference by at most 1e-4 rad.
PAPER_ROUNDING = 1e-4


@pytest.fixture(scope="module")
def ne39() -> NE39:
    return load_system("ne39")


@pytest.fixture(scope="module")
def ne39_paper() -> NE39:
    return load_system("ne39_paper")


def f_loop(sys: NE39, x: np.ndarray) -> np.ndarray:
    """The paper's equations written out machine by machine (no vectorisation tricks)."""
    out = np.zeros_like(x)
    for n in range(x.shape[0]):
        for i in range(10):
            w_i, d_i = x[n, 2 * i], x[n, 2 * i + 1]
            acc = sys.Pm[i] - sys.D[i] * (w_i - OMEGA0) / OMEGA0 - sys.E[i] ** 2 * sys.G[i, i]
            for j in range(10):
                if j == i:
                    continue
                d_j = x[n, 2 * j + 1]
                acc -= sys.E[i] * sys.E[j] * (sys.B[i, j] * np.sin(d_i - d_j)
                                              + sys.G[i, j] * np.cos(d_i - d_j))
            out[n, 2 * i] = OMEGA0 / (2 * sys.H[i]) * acc
            out[n, 2 * i + 1] = w_i - OMEGA0
    return out


@pytest.mark.parametrize("name", ["ne39", "ne39_paper"])
def test_equilibrium_is_zero_of_f(name):
    sys = load_system(name)
    res = np.abs(sys.f(sys.equilibrium[None, :])).max()
    print(f"{name}: |f(x0)|_inf = {res:.3e}")
    assert res < 1e-8
    assert np.allclose(sys.equilibrium[0::2], 120 * np.pi)


def test_powerflow_dispatch_reproduced(ne39):
    # Pm equals case39's solved generator outputs (MW / 100).
    pg = np.real(ne39.network.S_gen)
    assert np.allclose(ne39.Pm, pg, atol=1e-9)
    assert np.isclose(pg[0], 2.5) and np.isclose(pg[9], 10.0)


def test_angle_differences_vs_paper(ne39, ne39_paper):
    paper_diff = PAPER_DELTA0 - PAPER_DELTA0[-1]
    ours = ne39.delta0 - ne39.delta0[-1]
    dev = np.abs(ours - paper_diff)
    print(f"power-flow equilibrium vs paper: max deviation {dev.max():.5f} rad "
          f"at machine {dev.argmax() + 1}; per machine {np.round(dev, 4)}")
    # The paper's delta0 is NOT an equilibrium of the public data: its angle differences are
    # farther from ours than the paper's rounding explains (NOTES.md gives the numbers) ...
    assert dev.max() > 100 * PAPER_ROUNDING
    # ... and f at the paper's angles (with the public dispatch) is far from zero, where at
    # our equilibrium it is < 1e-8 (test_equilibrium_is_zero_of_f)
    x_paper = np.empty(2 * len(PAPER_DELTA0))
    x_paper[0::2], x_paper[1::2] = OMEGA0, PAPER_DELTA0
    accel = np.abs(ne39.f(x_paper[None, :])[0, 0::2])
    print(f"|d omega/dt| at the paper's delta0: max {accel.max():.3g} rad/s^2")
    assert accel.max() > 1.0
    # The 'paper' variant reproduces the paper's angles exactly ...
    paper_dev = np.abs((ne39_paper.delta0 - ne39_paper.delta0[-1]) - paper_diff).max()
    print(f"paper variant: max deviation {paper_dev:.1e} rad")
    assert paper_dev < 1e-15
    # ... at the price of a dispatch far from case39's (e.g. machine 10 above 1300 MW).
    assert ne39_paper.Pm[9] * 100 > 1300 and abs(ne39_paper.Pm[0] - 2.5) > 2.0


def test_inertia_and_reactance_on_system_base(ne39):
    expected_H = [42.0, 30.3, 35.8, 28.6, 26.0, 34.8, 26.4, 24.3, 34.5, 500.0]
    expected_xd = [0.031, 0.0697, 0.0531, 0.0436, 0.132, 0.05, 0.049, 0.057, 0.057, 0.006]
    np.testing.assert_allclose(ne39.H, expected_H, rtol=1e-12)
    np.testing.assert_allclose(ne39.xd, expected_xd, rtol=1e-12)
    assert list(ne39.gen_buses) == list(range(30, 40))


def test_jacobian_matches_finite_differences(ne39):
    x = ne39.equilibrium + np.random.default_rng(1).uniform(-0.3, 0.3, ne39.dim)
    J = ne39.jacobian(x)
    eps = 1e-6
    Jfd = np.empty_like(J)
    for k in range(ne39.dim):
        e = np.zeros(ne39.dim)
        e[k] = eps
        Jfd[:, k] = (ne39.f((x + e)[None])[0] - ne39.f((x - e)[None])[0]) / (2 * eps)
    assert np.abs(J - Jfd).max() < 1e-6 * max(1.0, np.abs(J).max())


@pytest.mark.parametrize("name", ["ne39", "ne39_paper"])
def test_linearisation_stable_up_to_angle_shift(name):
    sys = load_system(name, D=100.0)
    lam, vec = np.linalg.eig(sys.jacobian(sys.equilibrium))
    small = np.abs(lam) < 1e-6
    print(f"{name}: eigenvalue closest to 0: {lam[small]}, others max Re = "
          f"{lam[~small].real.max():.4f}")
    assert small.sum() == 1
    v = np.real(vec[:, small][:, 0])
    shift = np.tile([0.0, 1.0], 10) / np.sqrt(10)
    assert abs(abs(v @ shift) / np.linalg.norm(v) - 1) < 1e-8
    assert lam[~small].real.max() < 0


def test_no_damping_is_only_marginally_stable():
    sys = load_system("ne39", D=0.0)
    lam = np.linalg.eigvals(sys.jacobian(sys.equilibrium))
    small = np.abs(lam) < 1e-6
    assert small.sum() == 2  # angle shift plus a common speed change: no damping
    assert np.abs(lam[~small].real).max() < 1e-10


def test_vectorised_f_matches_loop_numpy_and_torch(ne39, ne39_paper):
    rng = np.random.default_rng(0)
    for sys in (ne39, ne39_paper):
        x = rng.uniform(sys.region.low, sys.region.high, (25, sys.dim))
        x[:5] *= rng.uniform(0.5, 1.5, (5, sys.dim))  # also far outside R
        ref = f_loop(sys, x)
        assert np.abs(sys.f(x) - ref).max() < 1e-10
        ft = sys.f(torch.as_tensor(x, dtype=torch.float64))
        assert ft.dtype == torch.float64
        assert np.abs(ft.numpy() - ref).max() < 1e-10
        F, W = sys.f_and_W(torch.as_tensor(x))
        np.testing.assert_allclose(W.numpy(), (ref * ref).sum(1) / 1000, rtol=1e-12)
        np.testing.assert_allclose(sys.W(x), (ref * ref).sum(1) / 1000, rtol=1e-12)
        assert np.abs(F.numpy() - ref).max() < 1e-10


def test_region_box(ne39):
    half = ne39.region.high - ne39.equilibrium
    np.testing.assert_allclose(half, np.tile([1.5, 0.4 * np.pi], 10))
    np.testing.assert_allclose(ne39.equilibrium - ne39.region.low, half)


def test_load_system_and_parameters(ne39):
    assert ne39.dim == 20 and np.all(ne39.D == 100.0)
    assert ne39.state_names[:2] == ["omega_1", "delta_1"]
    assert ne39.f(np.tile(ne39.equilibrium, (7, 1))).shape == (7, 20)
    assert np.all(load_system("ne39", D=50).D == 50.0)
    Ds = np.linspace(50, 150, 10).tolist()
    np.testing.assert_allclose(load_system("ne39", D=Ds).D, Ds)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"D": -1}, "D=-1"),
        ({"Dx": 1}, "Dx"),
        ({"D": [1.0, 2.0, 3.0]}, re.escape("[1.0, 2.0, 3.0]")),
        ({"equilibrium": "foo"}, "'foo'"),
    ],
)
def test_bad_parameters_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        load_system("ne39", **kwargs)


def test_non_finite_damping_raises():
    with pytest.raises(ValueError, match="nan"):
        NE39(D=float("nan"))


def test_fault_zero_duration_is_equilibrium(ne39):
    np.testing.assert_array_equal(simulate_fault(ne39, 16, 0.0), ne39.equilibrium)


def test_short_fault_accelerates_machines(ne39):
    x = simulate_fault(ne39, 16, 0.05)
    dw = x[0::2] - OMEGA0
    print("speed deviations after a 0.05 s fault at bus 16:", np.round(dw, 3))
    assert np.abs(x - ne39.equilibrium).max() > 0.1
    # The shorted bus takes electrical load off every machine: all speed up, the
    # 500 s New York equivalent least.
    assert np.all(dw > 0)
    assert dw.argmin() == 9
    # Angles moved by about dw * t / 2 (uniform acceleration from rest).
    np.testing.assert_allclose(x[1::2] - ne39.delta0, dw * 0.05 / 2, rtol=0.05)


@pytest.mark.parametrize("bus", [0, 40, 45, 16.0, "16", True])
def test_fault_bad_bus(ne39, bus):
    with pytest.raises(ValueError, match="bus"):
        simulate_fault(ne39, bus, 0.05)


@pytest.mark.parametrize("t", [-0.1, float("inf")])
def test_fault_bad_time(ne39, t):
    with pytest.raises(ValueError, match="t_clear"):
        simulate_fault(ne39, 16, t)


def test_topology_png(ne39, tmp_path):
    from zubov_exp.plotting.topology import plot_ne39_topology

    out = plot_ne39_topology(ne39, tmp_path / "fig" / "ne39_topology.png")
    assert out.is_file() and out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
