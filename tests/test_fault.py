"""Switched NE39 networks (a bus shorted, a branch out) against a direct 49-node solve."""

from __future__ import annotations

import numpy as np
import pytest

from zubov_exp.systems import load_system
from zubov_exp.systems.ne39 import electrical_power, reduced_admittance
from zubov_exp.systems.ne39_fault import check_no_island, fault_networks, find_branch, switched_admittance


@pytest.fixture(scope="module")
def ne39():
    return load_system("ne39")


def direct_generator_power(ne39, E: np.ndarray, faulted_bus=None, tripped_line=None):
    """Electrical power of the 10 machines for internal EMFs ``E`` (complex), from the full
    network equations ``I = Y V`` over the 39 buses and 10 internal nodes.

    Built without the package's network code: pypower's ``makeYbus`` of ``case39`` with
    the tripped branch switched off (``BR_STATUS = 0``), the loads as constant admittances
    from the solved flow, each machine an admittance ``1/(j x'_d)`` between its internal
    node and its terminal. Unknowns: the bus voltages (zero current injected at every bus
    but the shorted one, whose voltage is zero); then ``I_g = (E - V_t) / (j x'_d)``.
    """
    from pypower.api import case39
    from pypower.ext2int import ext2int
    from pypower.idx_brch import BR_STATUS
    from pypower.makeYbus import makeYbus

    ppc = ext2int(case39())
    branch = ppc["branch"].copy()
    if tripped_line is not None:
        rows = [i for i, (f, t) in enumerate(branch[:, :2].astype(int) + 1)  # 0-based inside
                if {f, t} == set(tripped_line)]
        assert len(rows) == 1
        branch[rows[0], BR_STATUS] = 0
    Ybus = makeYbus(ppc["baseMVA"], ppc["bus"], branch)[0].toarray()
    net = ne39.network
    n, m = 39, 10
    Y = np.zeros((n + m, n + m), dtype=complex)
    Y[:n, :n] = Ybus + np.diag(np.conj(net.S_load) / np.abs(net.V) ** 2)
    for i, bus in enumerate(net.gen_buses):
        y = 1.0 / (1j * net.xd[i])
        b = bus - 1
        Y[b, b] += y
        Y[n + i, n + i] += y
        Y[b, n + i] -= y
        Y[n + i, b] -= y
    # rows of the buses with zero injection; the faulted bus has V = 0 (its column goes)
    free = [b for b in range(n) if faulted_bus is None or b != faulted_bus - 1]
    A = Y[np.ix_(free, free)]
    rhs = -Y[np.ix_(free, range(n, n + m))] @ E
    V = np.zeros(n, dtype=complex)
    V[free] = np.linalg.solve(A, rhs)
    Vt = V[net.gen_buses - 1]
    I = (E - Vt) / (1j * net.xd)
    return np.real(E * np.conj(I))


CASES = [(None, None), (16, None), (30, None), (39, None), (None, (16, 17)), (16, (16, 17)),
         (4, (4, 14)), (None, (26, 29)), (21, (21, 22))]


@pytest.mark.parametrize("faulted, line", CASES)
def test_reduced_model_matches_direct_network_solve(ne39, faulted, line):
    rng = np.random.default_rng(0)
    branch = None if line is None else find_branch(ne39, line)
    Y = switched_admittance(faulted, branch)
    for _ in range(3):
        delta = ne39.delta0 + rng.uniform(-1.0, 1.0, 10)
        E = ne39.E * np.exp(1j * delta)
        expected = direct_generator_power(ne39, E, faulted, line)
        got = electrical_power(delta, ne39.E, Y.real, Y.imag)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9 * np.abs(expected).max())


def test_direct_solve_reproduces_the_power_flow(ne39):
    """The reference itself: at the equilibrium the machines deliver the flow's dispatch."""
    E = ne39.E * np.exp(1j * ne39.delta0)
    np.testing.assert_allclose(direct_generator_power(ne39, E), ne39.network.S_gen.real,
                               atol=1e-9)


@pytest.mark.parametrize("faulted", [None, 1, 16, 30, 39])
def test_no_trip_equals_reduced_admittance(faulted):
    np.testing.assert_allclose(switched_admittance(faulted), reduced_admittance(faulted),
                               atol=1e-12)


def test_trip_changes_the_network(ne39):
    Y0, Y1 = switched_admittance(None), switched_admittance(None, find_branch(ne39, (16, 17)))
    assert np.abs(Y1 - Y0).max() > 0.1
    np.testing.assert_allclose(Y1, Y1.T, atol=1e-12)  # no phase shifters: still symmetric


def test_find_branch_either_order(ne39):
    i = find_branch(ne39, (16, 17))
    assert find_branch(ne39, (17, 16)) == i
    assert set(ne39.network.branches[i].tolist()) == {16, 17}


@pytest.mark.parametrize("line, match", [
    ((1, 3), "no branch joins buses 1 and 3"),
    ((16, 16), "no branch joins buses 16 and 16"),
    ((16, 99), "no branch joins buses 16 and 99"),
    (("a", 2), "pair of bus numbers"),
    ((16,), "pair of bus numbers"),
    (16, "pair of bus numbers"),
    ((16.0, 17.0), "pair of bus numbers"),
])
def test_find_branch_bad(ne39, line, match):
    with pytest.raises(ValueError, match=match):
        find_branch(ne39, line)


@pytest.mark.parametrize("line, cut", [((2, 30), "[30]"), ((29, 38), "[38]"), ((10, 32), "[32]")])
def test_trip_that_islands_raises(ne39, line, cut):
    with pytest.raises(ValueError, match=r"islands the network \(buses \[") as err:
        check_no_island(ne39, find_branch(ne39, line))
    assert cut in str(err.value) and "\n" not in str(err.value)


def test_islanding_trips_are_the_bridges(ne39):
    """The trips refused are exactly the bridges of the bus graph (networkx); the six trips
    of the CCT cases are not among them."""
    nx = pytest.importorskip("networkx")
    graph = nx.Graph([tuple(b) for b in ne39.network.branches.tolist()])
    bridges = {frozenset(e) for e in nx.bridges(graph)}
    refused = set()
    for i, (f, t) in enumerate(ne39.network.branches.tolist()):
        try:
            check_no_island(ne39, i)
        except ValueError:
            refused.add(frozenset((f, t)))
    assert refused == bridges and len(bridges) >= 10
    for line in [(16, 17), (4, 14), (21, 22), (26, 29), (15, 16), (2, 3)]:
        assert frozenset(line) not in refused


@pytest.mark.parametrize("bus, line, match", [
    (40, None, "bus must be one of"),
    (0, None, "bus must be one of"),
    ("16", None, "bus must be one of"),
    (16, (4, 14), "does not touch the faulted bus 16"),
    (16, (1, 3), "no branch joins"),
    (30, (2, 30), "islands the network"),
])
def test_fault_networks_bad(ne39, bus, line, match):
    with pytest.raises(ValueError, match=match):
        fault_networks(ne39, bus, line)


def test_fault_networks_good(ne39):
    assert fault_networks(ne39, 16) == (16, None)
    bus, branch = fault_networks(ne39, 16, (17, 16))
    assert bus == 16 and set(ne39.network.branches[branch].tolist()) == {16, 17}
