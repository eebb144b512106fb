"""New England 10-machine 39-bus system, classical model (Kang, Sun & Xu, Section 5).

Equations (paper eq. ``eq_powersystem``), for machines :math:`i = 1, \\dots, 10`:

.. math::

    \\dot\\omega_i = \\frac{\\omega_0}{2 H_i}\\Big( P_{m,i} - D_i \\frac{\\omega_i - \\omega_0}{\\omega_0}
        - E_i^2 G_{ii} - \\sum_{j \\ne i} E_i E_j \\big[B_{ij}\\sin(\\delta_i - \\delta_j)
        + G_{ij}\\cos(\\delta_i - \\delta_j)\\big]\\Big), \\qquad
    \\dot\\delta_i = \\omega_i - \\omega_0,

with :math:`\\omega_0 = 120\\pi` rad/s and the state ordered
``x = [omega_1, delta_1, ..., omega_10, delta_10]``. Units: :math:`P_m, E, G, B` in per unit
on the 100 MVA system base, :math:`H_i` in seconds on that base, :math:`D_i` in per unit
(power per unit of relative speed deviation), so the bracket is in pu of power and
:math:`\\omega_0 / (2 H_i)` [rad/s per s] turns it into rad/s^2: the formula is
dimensionally consistent as written.

Data
----
The system is the "New England" case of T. Athay, R. Podmore, S. Virmani, "A Practical
Method for the Direct Analysis of Transient Stability", IEEE Trans. PAS-98 (1979) 573-584.

* Network, loads and dispatch: ``pypower.case39`` (the MATPOWER port of Athay's data),
  solved with pypower's Newton power flow. pypower is used for the network because it
  ships the case as Python code (no data file or download), is pure Python and is a
  maintained port of MATPOWER, the reference implementation of ``case39``; pandapower
  wraps the same data with a heavier stack, and ANDES' own ``ieee39`` power flow uses a
  different dispatch (generator 1 at 436 MW instead of 250 MW, etc.).
* Machines: ANDES 2.0.0, ``andes/cases/ieee39/ieee39_full.xlsx``, sheet ``GENROU``,
  columns ``M`` (= 2H) and ``xd1`` (x'_d), rows mapped by their ``bus`` column to buses
  30..39. Those numbers are Athay's, given on a **1000 MVA** machine base (the ``Sn``
  column, 836-1684 MVA, does not describe them): on the 100 MVA system base
  ``H = 10 * M / 2`` and ``x'_d = xd1 / 10``, which gives the classical table
  ``H = [42.0, 30.3, 35.8, 28.6, 26.0, 34.8, 26.4, 24.3, 34.5, 500]`` s and
  ``x'_d = [0.031, 0.0697, 0.0531, 0.0436, 0.132, 0.05, 0.049, 0.057, 0.057, 0.006]`` pu
  (as in Pai, *Energy Function Analysis for Power System Stability*, 1989).

The model is a :class:`~zubov_exp.systems.grid.SwingGrid` of that case (one code path for
every grid: power flow, load admittances, internal nodes, Kron reduction); this module fixes
the case, the machine table and the paper's equilibrium. Model reduction: loads become
constant admittances :math:`y = (P - jQ)/|V|^2` at their buses; each generator's internal
node is joined to its terminal by :math:`1/(j x'_d)`;
:math:`E_i \\angle \\delta_i = V_t + j x'_d I` with :math:`I = \\overline{S/V_t}` from the
flow; Kron reduction to the 10 internal nodes gives :math:`Y = G + jB`. ``Pm`` is the
electrical power at the equilibrium, so ``f(x0) = 0`` to round-off.
"""

from __future__ import annotations

import functools

import numpy as np

from zubov_exp.systems import grid as _grid
from zubov_exp.systems.grid import (  # noqa: F401
    GridNetwork,
    SwingGrid,
    _as_kind,
    _coupling,
    angle_drift,
    coi_angle,
    coi_drift_matrix,
    coi_relative,
    electrical_power,
    per_machine,
    pole_slipped,
    swing_params,
    swing_rhs,
)

OMEGA0 = 120.0 * np.pi
N_MACHINES = 10
#: Generator i sits at bus 29 + i (generator 10 = New York equivalent at bus 39).
GEN_BUSES = tuple(range(30, 40))
#: Equilibrium angles quoted by the paper (rad). Not an equilibrium of the public data,
#: see experiments/ne39/NOTES.md.
PAPER_DELTA0 = np.array(
    [-0.0335, 0.0470, 0.1586, 0.1641, 0.1114, 0.1726, 0.2220, 0.1243, 0.2723, -0.1726]
)
#: Athay's machine data are on this base, whatever the ``Sn`` column of the xlsx says.
MACHINE_BASE_MVA = 1000.0
EQUILIBRIUM_CHOICES = ("powerflow", "paper")
STABILITY_CHOICES = _grid.STABILITY_CHOICES
#: The solved case and its machines (the name predates
#: :class:`~zubov_exp.systems.grid.GridNetwork`).
NE39Network = GridNetwork
#: The network of :class:`NE39`, as :class:`~zubov_exp.systems.grid.SwingGrid` takes it.
NETWORK = "pypower:case39"


@functools.lru_cache(maxsize=1)
def _andes_machine_data() -> tuple[np.ndarray, np.ndarray]:
    """``(H, xd)`` on the 100 MVA base for buses 30..39 from ANDES' ``ieee39_full.xlsx``."""
    import openpyxl

    path = _grid.andes_cases_folder() / "ieee39" / "ieee39_full.xlsx"
    if not path.is_file():  # pragma: no cover - depends on the installed package
        raise FileNotFoundError(f"ANDES case file not found: {path}")
    wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    try:
        rows = list(wb["GENROU"].iter_rows(values_only=True))
    finally:
        wb.close()
    header = list(rows[0])
    col = {name: header.index(name) for name in ("bus", "M", "xd1")}
    data = {int(r[col["bus"]]): r for r in rows[1:] if r[col["bus"]] is not None}
    missing = [b for b in GEN_BUSES if b not in data]
    if missing:  # pragma: no cover
        raise ValueError(f"{path}: sheet GENROU has no machine at bus(es) {missing}")
    M = np.array([float(data[b][col["M"]]) for b in GEN_BUSES])
    xd1 = np.array([float(data[b][col["xd1"]]) for b in GEN_BUSES])
    return M / 2.0 * MACHINE_BASE_MVA / 100.0, xd1 * 100.0 / MACHINE_BASE_MVA


def machines() -> dict:
    """NE39's machine table as :class:`~zubov_exp.systems.grid.SwingGrid` takes it."""
    H, xd = _andes_machine_data()
    return {"H": H.tolist(), "xd": xd.tolist(), "frequency": 60.0}


def build_network() -> GridNetwork:
    """Solve ``case39`` with pypower and attach the machine data (cached, read-only)."""
    net = _grid.build_network(NETWORK, machines())
    if not np.array_equal(net.bus_ids, np.arange(1, 40)):  # pragma: no cover
        raise RuntimeError(f"case39 buses are expected to be 1..39 in order, got {net.bus_ids}")
    if not np.array_equal(net.gen_buses, np.array(GEN_BUSES)):  # pragma: no cover
        raise RuntimeError(f"case39 generators expected at buses 30..39, got {net.gen_buses}")
    return net


def reduced_admittance(faulted_bus: int | None = None) -> np.ndarray:
    """Kron-reduced admittance among the 10 internal EMFs, ``faulted_bus`` shorted
    (:func:`zubov_exp.systems.grid.kron_reduce` of :func:`build_network`; cached)."""
    return _grid.kron_reduce(build_network(), faulted_bus)


def _check_D(D) -> np.ndarray:
    return per_machine(D, N_MACHINES, "D", "ne39")


class NE39(SwingGrid):
    """The 10-machine 39-bus New England system, classical model, 20 states: the
    :class:`~zubov_exp.systems.grid.SwingGrid` of ``pypower:case39`` with Athay's machines.

    Parameters
    ----------
    D : float or list of 10 floats
        Damping :math:`D_i` in pu (power per unit relative speed). The paper gives none;
        the default 100 is documented in ``conf/system/ne39.yaml``.
    equilibrium : {"powerflow", "paper"}
        ``"powerflow"``: :math:`\\delta_0` = internal angles of the solved flow and
        :math:`P_m` = its dispatch. ``"paper"``: :math:`\\delta_0` = the paper's quoted
        angles and :math:`P_m := P_e(\\delta_0)` so that they are an equilibrium.
    stability : {"resync", "no_slip"}
        What counts as stable; it decides ``W`` and the early stop.
        ``"resync"`` (default, the paper's): :math:`W = f^\\top f / 1000`, which vanishes
        on every equilibrium, so a trajectory that slips a pole and resynchronises
        :math:`2\\pi` away converges (V < 1).

        ``"no_slip"`` (transient stability as power engineers judge it): angles are
        measured from the inertia-weighted centre of angle (COI,
        :math:`\\delta_{coi} = \\sum_i H_i\\delta_i / \\sum_i H_i`). Algorithm 1 stops a
        sample as unstable (``Status.POLE_SLIP``, V = 1) after the first accepted step at
        which some COI-relative angle has drifted more than :math:`2\\pi` from its
        equilibrium value (:func:`pole_slipped`), and

        .. math::

            W(x) = |J\\,(x - x_e)|^2 / 1000, \\qquad J = \\partial f/\\partial x\\,(x_e),

        in unwrapped angles (no reduction modulo :math:`2\\pi`). ``J`` maps a common shift of
        all angles to zero and nothing else: its null space is exactly that line
        (``J e = 0`` forces :math:`\\omega = \\omega_0` from the angle rows and then
        :math:`\\partial P_e/\\partial\\delta \\cdot e_\\delta = 0`, whose null space is the
        common shift because the network is connected). So ``W`` is a quadratic form in
        :math:`(\\omega - \\omega_0,` COI-relative :math:`\\delta - \\delta_0)`: continuous,
        :math:`\\ge 0`, zero exactly on the equilibrium line
        :math:`\\{(\\omega_0, \\delta_0 + c\\mathbf{1})\\}` and bounded below by
        :math:`\\lambda\\,\\mathrm{dist}(x, \\text{line})^2` (``lambda`` the smallest nonzero
        eigenvalue of :math:`J^\\top J / 1000`): positive definite with respect to the
        equilibrium set, which is what Zubov's theorem asks of ``W``. It is invariant under
        the common shift, like ``f``, and it equals the paper's :math:`f^\\top f / 1000` to
        second order at the line, so ``M``, ``alpha`` and ``delta_I`` keep their meaning.
        On the :math:`2\\pi` copies of the equilibrium it is positive, so a
        slip-and-resync trajectory cannot converge even if the slip test were to miss it
        (its ``z`` grows without bound).
    """

    name = "ne39"
    source = ("Athay, Podmore & Virmani (1979) New England 39-bus case: network and dispatch "
              "from pypower case39, H and x'_d from andes ieee39_full.xlsx (1000 MVA base)")
    #: state indices of the rotor angles delta_1..delta_10 (x = [omega_1, delta_1, ...]); the
    #: angle-difference network inputs read them (NetworkConfig.for_system)
    angle_indices = tuple(range(1, 2 * N_MACHINES, 2))
    #: data-set keys as before NE39 became a SwingGrid (no case name, no frequency)
    _describe_case = False
    #: the one-line diagram's title and generator legend (plotting/topology.py)
    topology_labels = {
        "title": "New England 10-machine 39-bus system (46 branches; pypower case39)",
        "generators": "generator bus (G1-G9: buses 30-38, G10: New York equiv., bus 39)"}

    def __init__(self, D: float | list[float] = 100.0, equilibrium: str = "powerflow",
                 stability: str = "resync"):
        if not isinstance(equilibrium, str) or equilibrium not in EQUILIBRIUM_CHOICES:
            raise ValueError(
                f"ne39: equilibrium must be one of {list(EQUILIBRIUM_CHOICES)}, "
                f"got {equilibrium!r}"
            )
        if not isinstance(stability, str) or stability not in STABILITY_CHOICES:
            raise ValueError(
                f"ne39: unknown stability notion {stability!r}; expected one of "
                f"{list(STABILITY_CHOICES)}"
            )
        D = _check_D(D)
        build_network()  # the case's shape checks
        super().__init__(NETWORK, machines(), D=D.tolist(),
                         equilibrium="powerflow" if equilibrium == "powerflow"
                         else PAPER_DELTA0.tolist(),
                         stability=stability, name="ne39")
        self.equilibrium_choice = equilibrium
