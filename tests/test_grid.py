"""Grids from case files (:class:`zubov_exp.systems.SwingGrid`): every shipped grid config,
NE39 as one of them, faults and CCTs on grids other than NE39, and the ANDES checks."""

from __future__ import annotations

import numpy as np
import pytest

import zubov_exp as zx
from zubov_exp.systems import SwingGrid, load_system
from zubov_exp.systems.grid import (
    andes_case_path,
    electrical_power,
    fault_networks,
    find_branch,
    kron_reduce,
    simulate_fault,
)

GRIDS = {"kundur": 4, "ieee14": 5, "wscc9": 3, "wecc": 29, "npcc": 48, "ne39": 10}


class _Built(dict):
    def __missing__(self, name):
        self[name] = system = load_system(name)
        return system


@pytest.fixture(scope="session")
def grids():
    """Each grid config built once per session, when a test first asks for it (each takes
    well under a second once pypower is imported)."""
    return _Built()


@pytest.mark.parametrize("name", list(GRIDS))
def test_every_grid_builds_an_equilibrium_with_a_stable_linearisation(grids, name):
    """|f(x_e)| <= 1e-10, and the Jacobian at x_e has one zero eigenvalue (the common
    shift of all angles, the line of equilibria) and every other real part negative."""
    s = grids[name]
    assert isinstance(s, SwingGrid) and s.dim == 2 * GRIDS[name] == len(s.state_names)
    assert np.abs(s.f(s.equilibrium[None])[0]).max() <= 1e-10
    ev = np.linalg.eigvals(s.jacobian(s.equilibrium))
    ev = ev[np.argsort(-ev.real)]
    assert abs(ev[0]) <= 1e-8  # the common shift
    assert ev[1:].real.max() < -1e-3
    J = s.jacobian(s.equilibrium)
    shift = np.zeros(s.dim)
    shift[1::2] = 1.0
    assert np.abs(J @ shift).max() <= 1e-9
    # R as NE39's: +-1.5 rad/s and +-0.4 pi per machine around the equilibrium
    np.testing.assert_allclose(s.region.high - s.equilibrium, np.tile([1.5, 0.4 * np.pi],
                                                                      GRIDS[name]), rtol=1e-12)
    assert s.omega0 == 2.0 * np.pi * 60.0 == 120.0 * np.pi


@pytest.mark.parametrize("name", list(GRIDS))
def test_reduced_network_carries_the_power_flow(grids, name):
    """P_m = P_e(delta_0) of the Kron-reduced network equals each generator's power in the
    solved flow (the load admittances, internal nodes and reduction lose nothing)."""
    s = grids[name]
    net = s.network
    np.testing.assert_allclose(s.Pm, net.S_gen.real, rtol=0, atol=1e-8)
    # and the internal EMF reproduces the terminal voltage: E - j x'_d I = V_t
    Vt = net.V[net.gen_rows]
    I = np.conj(net.S_gen / Vt)
    np.testing.assert_allclose(net.E_complex - 1j * net.xd * I, Vt, rtol=0, atol=1e-12)


def test_ne39_is_the_swing_grid_of_its_case(grids):
    """NE39 is a SwingGrid of pypower:case39 with its machine table: the generic class
    gives the same f, equilibrium and coupling (the same arithmetic in the same order)."""
    from zubov_exp.systems import ne39

    s = grids["ne39"]
    generic = SwingGrid("pypower:case39", ne39.machines(), D=100.0, name="ne39")
    np.testing.assert_array_equal(generic.equilibrium, s.equilibrium)
    np.testing.assert_array_equal(generic._params[None]["K"], s._params[None]["K"])
    x = s.equilibrium + np.random.default_rng(0).uniform(-1, 1, (50, 20))
    np.testing.assert_array_equal(generic.f(x), s.f(x))
    assert "network" not in s.describe() and generic.describe()["network"] == "pypower:case39"


def test_machine_data_are_converted_to_the_system_base(grids):
    """wecc's GENCLS rows (M, D, xd1 on the machine rating Sn) on the 100 MVA base:
    H = M Sn / 200, D = D Sn / 100, x'_d = xd1 100 / Sn, machines in the generator order."""
    import openpyxl

    wb = openpyxl.load_workbook(andes_case_path("wecc/wecc_gencls.xlsx"), read_only=True)
    rows = list(wb["GENCLS"].iter_rows(values_only=True))
    wb.close()
    col = {k: rows[0].index(k) for k in ("gen", "bus", "Sn", "M", "D", "xd1")}
    table = sorted(rows[1:], key=lambda r: r[col["gen"]])
    s = grids["wecc"]
    Sn = np.array([r[col["Sn"]] for r in table], dtype=float)
    np.testing.assert_allclose(s.H, np.array([r[col["M"]] for r in table]) * Sn / 200, rtol=1e-14)
    np.testing.assert_allclose(s.D, np.array([r[col["D"]] for r in table]) * Sn / 100, rtol=1e-14)
    np.testing.assert_allclose(s.xd, np.array([r[col["xd1"]] for r in table]) * 100 / Sn,
                               rtol=1e-14)
    assert s.gen_buses.tolist() == [int(r[col["bus"]]) for r in table]


def test_zero_damping_needs_a_config_value(grids):
    """kundur's case has D = 0: the config's D_missing sets D = 2 H rate; without it the
    build refuses (no asymptotic stability, Algorithm 1 could not converge)."""
    s = grids["kundur"]
    np.testing.assert_allclose(s.D, 2.0 * s.H * 0.5, rtol=1e-15)
    with pytest.raises(ValueError, match=r"kundur: the case gives no damping for machine\(s\) "
                                         r"\[1, 2, 3, 4\]; set D or D_missing"):
        load_system("kundur", D_missing=None)
    np.testing.assert_array_equal(load_system("kundur", D=[1, 2, 3, 4]).D, [1.0, 2.0, 3.0, 4.0])


@pytest.mark.parametrize("kwargs, match", [
    ({"network": "case39"},
     "network must be 'pypower:<case>' or 'andes:<case file>', got 'case39'"),
    ({"network": "pypower:nosuch"}, "no such pypower case"),
    ({"network": "pypower:case9"}, "a pypower case has no machine data"),
    ({"network": "pypower:case9", "machines": {"H": [1.0, 2.0], "xd": [0.1, 0.1]}},
     "3 generators in the case, but 2 inertias"),
    ({"network": "andes:no/such.xlsx"}, "no such file on disk or in ANDES's case library"),
    ({"network": "andes:wecc/wecc_gencls.xlsx", "D": -1}, "damping D must be finite and >= 0"),
    ({"network": "andes:wecc/wecc_gencls.xlsx", "frequency": 0}, "frequency must be a positive"),
    ({"network": "andes:wecc/wecc_gencls.xlsx", "equilibrium": [0.0]},
     "equilibrium must be 'powerflow' or a list of 29 angles"),
    ({"network": "andes:wecc/wecc_gencls.xlsx", "region_omega": [1.0, 2.0]},
     "region_omega must be a scalar or a list of 29 values"),
])
def test_bad_grid_configs(kwargs, match):
    with pytest.raises(ValueError, match=match) as err:
        SwingGrid(**kwargs)
    assert "\n" not in str(err.value)


def test_adding_a_grid_is_one_config(tmp_path):
    """A case file on disk and one config node give a grid (no code)."""
    import shutil

    from zubov_exp.systems.registry import build_system

    case = tmp_path / "my_case.xlsx"
    shutil.copy(andes_case_path("ieee14/ieee14_full.xlsx"), case)
    s = build_system({"_target_": "zubov_exp.systems.SwingGrid", "name": "mine",
                      "network": f"andes:{case}", "D": 10.0, "region_delta": 0.5})
    assert s.name == "mine" and s.dim == 10 and np.all(s.D == 10.0)
    assert np.abs(s.f(s.equilibrium[None])).max() <= 1e-10
    np.testing.assert_allclose(s.region.high[1::2] - s.equilibrium[1::2], 0.5)


def test_faults_name_buses_by_their_numbers_in_the_case(grids):
    """wecc's buses are numbered 2..180 with gaps: a fault and a trip name them so."""
    s = grids["wecc"]
    assert s.bus_ids[0] == 2 and 1 not in s.bus_ids.tolist()
    with pytest.raises(ValueError, match="wecc fault: bus must be one of the case's bus numbers"):
        fault_networks(s, 1)
    from zubov_exp.systems.grid import check_no_island

    with pytest.raises(ValueError, match=r"tripping branch 3-8 islands the network \(buses "
                                         r"\[2, 3, 4\]"):
        fault_networks(s, 3, (8, 3))
    index = next(i for i in range(len(s.network.branches))
                 if _no_island(check_no_island, s, i))
    f, t = (int(v) for v in s.network.branches[index])
    bus, got = fault_networks(s, f, (t, f))
    assert bus == f and got == index == find_branch(s, (f, t))
    # the fault-on network: the faulted bus's row is deleted before the reduction
    Yf = kron_reduce(s.network, f)
    assert Yf.shape == (29, 29) and not np.allclose(Yf, s.reduced_admittance())


def _no_island(check, s, i) -> bool:
    try:
        check(s, i)
    except ValueError:
        return False
    return True


def test_fault_on_network_matches_a_direct_solve(grids):
    """kundur with bus 7 shorted: the reduced model's P_e equals that of the full network
    equations (bus voltages solved with V_7 = 0) for random internal EMFs."""
    s = grids["kundur"]
    net = s.network
    n, m = len(net.bus_ids), s.n_machines
    k = net.bus_rows[7]
    Y = np.array(net.Y_loaded)
    y = 1.0 / (1j * net.xd)
    Y[net.gen_rows, net.gen_rows] += y
    free = [r for r in range(n) if r != k]
    Yf = s.reduced_admittance(7)
    rng = np.random.default_rng(1)
    for _ in range(3):
        delta = s.delta0 + rng.uniform(-1, 1, m)
        E = s.E * np.exp(1j * delta)
        rhs = np.zeros(n, dtype=complex)
        rhs[net.gen_rows] = y * E
        V = np.zeros(n, dtype=complex)
        V[free] = np.linalg.solve(Y[np.ix_(free, free)], rhs[free])
        direct = np.real(E * np.conj(y * (E - V[net.gen_rows])))
        np.testing.assert_allclose(electrical_power(delta, s.E, Yf.real, Yf.imag), direct,
                                   rtol=0, atol=1e-9 * np.abs(direct).max())


def test_cct_and_post_fault_system_on_a_small_grid(grids):
    """wscc9 (damped harder, D = 2 H * 2, so that the verdicts settle fast): the
    time-domain CCT of a fault at bus 7, and a fault cleared by tripping a line; the no-slip
    verdict switches at the CCT."""
    from zubov_exp.transient import no_slip_verdict, post_fault_system

    s = load_system("wscc9", D_missing=2.0)
    res = zx.critical_clearing_time(s, 7, tol=1e-2, t_range=(0.01, 1.0))
    assert res.status == "ok" and 0.01 < res.cct < 1.0
    lo, hi = res.bracket
    post = post_fault_system(s, stability="no_slip")
    assert no_slip_verdict(post, simulate_fault(s, 7, lo)).verdict == "stable"
    assert no_slip_verdict(post, simulate_fault(s, 7, hi)).verdict == "unstable"
    tripped = post_fault_system(s, (7, 8), stability="no_slip")
    assert tripped.tripped_line == (7, 8) and np.abs(tripped.f(tripped.equilibrium)).max() < 1e-10
    assert abs(tripped.freq_offset) > 0


def test_fault_on_sampling_and_march_on_another_grid(grids):
    """fault-on states (data/fault_on.py) and the compiled march (FaultOnMarch) take any
    grid: the march's states equal scipy's fault-on trajectory."""
    from zubov_exp.data.fault_on import fault_on_states
    from zubov_exp.transient.faults import FaultOnMarch, fault_case

    s = grids["kundur"]
    st = fault_on_states(s, [7], 6, seed=0, t_max=0.5, clean_fraction=1.0)
    assert st.x.shape == (6, 8)
    ref = np.array([simulate_fault(s, 7, t) for t in st.t_clear])
    assert np.abs(st.x - ref).max() < 1e-6
    march = FaultOnMarch([fault_case(s, 7)], rtol=1e-9, atol=1e-9)
    march.advance([0], 0.3)
    assert np.abs(march.states(0, [0.3])[0] - simulate_fault(s, 7, 0.3)).max() < 1e-5


def test_topology_of_another_grid(grids, tmp_path):
    from zubov_exp.plotting.topology import plot_grid_topology

    out = plot_grid_topology(grids["wscc9"], tmp_path / "wscc9_topology.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


def test_transient_code_refuses_a_system_that_is_no_grid():
    from zubov_exp.transient import post_fault_system

    with pytest.raises(ValueError, match="needs a power grid"):
        post_fault_system(load_system("vdp"))


@pytest.mark.slow
def test_power_flow_matches_andes():
    """Our pypower flow of each ANDES case equals ANDES's own PFlow (bus voltages)."""
    import andes

    from zubov_exp.systems.grid import build_network

    andes.config_logger(40)
    for case in ("kundur/kundur_full.xlsx", "ieee14/ieee14_full.xlsx", "wecc/wecc_gencls.xlsx",
                 "npcc/npcc.xlsx"):
        net = build_network(f"andes:{case}")
        ss = andes.load(andes.get_case(case), setup=True, no_output=True, default_config=True)
        assert ss.PFlow.run()
        V = ss.Bus.v.v * np.exp(1j * ss.Bus.a.v)
        ours = net.V[[net.bus_rows[int(b)] for b in ss.Bus.idx.v]]
        assert np.abs(ours - V).max() < 1e-6, case


@pytest.mark.slow
def test_wecc_cct_against_andes_one_fault():
    """The ANDES check (studies/andes_check.py) for one fault at a coarse tolerance: both
    CCTs within tolerance + 5 ms, voltages after clearing away from the false root."""
    from zubov_exp.studies.andes_check import check

    table = check([31], tol=1e-2)
    row = table["faults"][0]
    assert row["status"] == "ok" and row["andes"]["status"] == "ok"
    assert abs(row["diff_ms"]) <= 5.0 + 10.0
    assert table["summary"]["min_v_after_clearing"] > 0.3
