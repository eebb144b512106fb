"""Three-phase bus faults on the New England 39-bus system (classical model).

A bolted three-phase fault at bus ``k`` forces :math:`V_k = 0`. The fault-on model is the
swing equation of :mod:`zubov_exp.systems.ne39` with the reduced admittance
:math:`Y^{f} = G^{f} + jB^{f}` obtained by deleting bus ``k`` from the augmented network
before the Kron reduction (:func:`zubov_exp.systems.ne39.reduced_admittance`). ``Pm``, ``E``,
``H`` and ``D`` are those of the pre-fault system. The fault is cleared at ``t_clear``
without any switching, so the post-fault network equals the pre-fault one and the returned
state is an initial condition for the pre-fault system ``system.f``.

Switched networks (the fault-on and post-fault networks of a fault cleared by tripping a
branch): :func:`switched_admittance` is the reduced admittance with a bus shorted and/or a
branch removed, :func:`find_branch` names a branch by its two buses, and
:func:`check_no_island` refuses a trip that splits the network.
"""

from __future__ import annotations

import functools
import numbers

import numpy as np

from zubov_exp.systems.ne39 import (NE39, build_network, reduced_admittance, swing_params,
                                    swing_rhs)


@functools.lru_cache(maxsize=1)
def _case_internal() -> tuple[float, np.ndarray, np.ndarray]:
    """``(baseMVA, bus, branch)`` of pypower's ``case39`` in internal numbering (read-only)."""
    from pypower.api import case39
    from pypower.ext2int import ext2int

    ppc = ext2int(case39())
    bus, branch = ppc["bus"].copy(), ppc["branch"].copy()
    if not np.array_equal(branch[:, :2].astype(int) + 1, build_network().branches):
        raise RuntimeError("case39: internal branch order differs from the solved case's")  # pragma: no cover
    bus.flags.writeable = branch.flags.writeable = False
    return float(ppc["baseMVA"]), bus, branch


@functools.lru_cache(maxsize=64)
def branch_admittance(index: int) -> np.ndarray:
    """The (39, 39) stamp of branch ``index`` (row of ``case39``'s branch table) in ``Y_bus``.

    Built by pypower's ``makeYbus`` from that one branch (series admittance, line charging,
    tap ratio and phase shift) with the bus shunts zeroed, so ``Y_bus - stamp`` is the bus
    admittance matrix of the network without the branch.
    """
    from pypower.idx_bus import BS, GS
    from pypower.makeYbus import makeYbus

    base, bus, branch = _case_internal()
    bus = bus.copy()
    bus[:, [GS, BS]] = 0.0
    Y = makeYbus(base, bus, branch[[int(index)]])[0].toarray()
    Y.flags.writeable = False
    return Y


def find_branch(system: NE39, line) -> int:
    """Row of the branch joining the two buses ``line = (a, b)`` (either order)."""
    try:
        a, b = (int(v) for v in line)
        ok = all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in line)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"ne39 fault: a branch is a pair of bus numbers such as (16, 17), got {line!r}")
    pairs = [tuple(p) for p in np.asarray(system.network.branches).tolist()]
    for i, (f, t) in enumerate(pairs):
        if {f, t} == {a, b} and a != b:
            return i
    raise ValueError(f"ne39 fault: no branch joins buses {a} and {b} in case39 "
                     f"(its 46 branches, e.g. {pairs[:3]}...), got {line!r}")


def check_no_island(system: NE39, index: int) -> None:
    """Raise ``ValueError`` if removing branch ``index`` splits the 39 buses into islands."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    br = np.delete(np.asarray(system.network.branches) - 1, int(index), axis=0)
    n = len(system.bus_ids)
    graph = coo_matrix((np.ones(len(br)), (br[:, 0], br[:, 1])), shape=(n, n))
    count, labels = connected_components(graph, directed=False)
    if count > 1:
        f, t = system.network.branches[int(index)]
        small = np.bincount(labels).argmin()
        cut = (np.nonzero(labels == small)[0] + 1).tolist()
        raise ValueError(f"ne39 fault: tripping branch {int(f)}-{int(t)} islands the network "
                         f"(buses {cut} lose their connection to the rest); pick another branch")


@functools.lru_cache(maxsize=256)
def switched_admittance(faulted_bus: int | None = None,
                        tripped_branch: int | None = None) -> np.ndarray:
    """Reduced admittance among the 10 internal EMFs with a bus shorted and/or a branch out.

    With :math:`y_i = 1/(j x'_{d,i})` joining internal node ``i`` to its terminal bus
    :math:`g_i`, the bus block is :math:`Y_{bb} = Y_{loaded} - Y_{branch} + \\mathrm{diag}(y)`
    at the terminals, and eliminating the buses gives
    :math:`Y = \\mathrm{diag}(y) - \\mathrm{diag}(y) Z_{gg} \\mathrm{diag}(y)` with
    :math:`Z = Y_{bb}^{-1}` over the buses that are kept (a shorted bus is deleted:
    :math:`V_k = 0`, its rows of :math:`Z` are zero). ``faulted_bus`` is a bus number,
    ``tripped_branch`` a row of the branch table (:func:`find_branch`). Cached, read-only.
    """
    net = build_network()
    Ybb = np.array(net.Y_loaded)
    if tripped_branch is not None:
        Ybb -= branch_admittance(int(tripped_branch))
    y = 1.0 / (1j * net.xd)
    g = net.gen_buses - 1
    Ybb[g, g] += y
    keep = np.ones(len(net.bus_ids), dtype=bool)
    if faulted_bus is not None:
        keep[int(faulted_bus) - 1] = False
    Zg = np.zeros((len(keep), len(g)), dtype=complex)  # columns g of Z, zero on the fault
    rhs = np.eye(len(keep))[np.ix_(keep, g)]
    Zg[keep] = np.linalg.solve(Ybb[np.ix_(keep, keep)], rhs)
    Yr = np.diag(y) - y[:, None] * Zg[g] * y[None, :]
    Yr.flags.writeable = False
    return Yr


def fault_on_params(system: NE39, bus: int) -> dict:
    """Swing parameters of ``system`` with bus ``bus`` shorted to ground."""
    Yf = reduced_admittance(int(bus))
    return swing_params(system.E, system.Pm, system.H, system.D, Yf.real, Yf.imag)


def fault_on_trajectory(system: NE39, bus: int, t_end: float, *, x0=None, rtol: float = 1e-10,
                        atol: float = 1e-10):
    """The fault-on trajectory of a bolted fault at ``bus`` on ``[0, t_end]``, from
    ``system.equilibrium`` or ``x0``, as a callable ``t (T,) -> x (T, 20)`` (scipy DOP853
    dense output)."""
    from scipy.integrate import solve_ivp

    p = fault_on_params(system, bus)
    start = system.equilibrium if x0 is None else np.asarray(x0, dtype=np.float64)
    sol = solve_ivp(lambda _t, y: swing_rhs(y, p), (0.0, float(t_end)), start, method="DOP853",
                    rtol=rtol, atol=atol, dense_output=True)
    if not sol.success:  # pragma: no cover
        raise RuntimeError(f"ne39 fault at bus {bus}: fault-on integration failed: {sol.message}")
    return lambda t: sol.sol(np.atleast_1d(np.asarray(t, dtype=np.float64))).T


def _check_bus(system: NE39, bus) -> int:
    buses = [int(b) for b in system.bus_ids]
    if isinstance(bus, bool) or not isinstance(bus, numbers.Integral) or int(bus) not in buses:
        raise ValueError(
            f"ne39 fault: bus must be one of the case's bus numbers {buses[0]}..{buses[-1]} "
            f"(internal generator nodes cannot be faulted), got {bus!r}"
        )
    return int(bus)


def simulate_fault(system: NE39, bus: int, t_clear: float, *, rtol: float = 1e-10,
                   atol: float = 1e-10) -> np.ndarray:
    """Post-fault state after a three-phase fault at ``bus`` cleared after ``t_clear`` s.

    Integrates :math:`\\dot x = f^{f}(x)` from ``system.equilibrium`` over
    :math:`[0, t_{clear}]` with scipy's DOP853.

    Parameters
    ----------
    system : NE39
        The pre-/post-fault system (either equilibrium variant, any damping).
    bus : int
        Faulted bus, a bus number of ``case39`` (1..39).
    t_clear : float
        Fault duration in seconds, ``>= 0``; ``0`` returns the equilibrium.
    rtol, atol : float
        Integrator tolerances.

    Returns
    -------
    numpy.ndarray
        The 20-state at clearing, ordered ``[omega_1, delta_1, ..., omega_10, delta_10]``.
    """
    from scipy.integrate import solve_ivp

    if not isinstance(system, NE39):
        raise TypeError(f"simulate_fault needs an NE39 system, got {type(system).__name__}")
    bus = _check_bus(system, bus)
    try:
        t_clear = float(t_clear)
    except (TypeError, ValueError):
        raise ValueError(f"ne39 fault: t_clear must be a number of seconds, got {t_clear!r}") from None
    if not np.isfinite(t_clear) or t_clear < 0:
        raise ValueError(f"ne39 fault: t_clear must be finite and >= 0 s, got {t_clear!r}")
    x0 = system.equilibrium.copy()
    if t_clear == 0.0:
        return x0
    p = fault_on_params(system, bus)
    sol = solve_ivp(lambda _t, y: swing_rhs(y, p), (0.0, t_clear), x0, method="DOP853",
                    rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover
        raise RuntimeError(f"ne39 fault at bus {bus}: integration failed: {sol.message}")
    return sol.y[:, -1].copy()


def fault_networks(system: NE39, bus, tripped_line=None) -> tuple[int, int | None]:
    """Check a fault case and return ``(bus, branch row or None)``.

    ``tripped_line`` (two bus numbers) is the branch the protection opens at clearing; it
    must exist, touch the faulted bus and leave the network in one piece.
    """
    bus = _check_bus(system, bus)
    if tripped_line is None:
        return bus, None
    index = find_branch(system, tripped_line)
    f, t = (int(v) for v in system.network.branches[index])
    if bus not in (f, t):
        raise ValueError(f"ne39 fault: the tripped branch {f}-{t} does not touch the faulted "
                         f"bus {bus}; the protection opens a branch at the fault")
    check_no_island(system, index)
    return bus, index
