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

Model reduction: loads become constant admittances :math:`y = (P - jQ)/|V|^2` at their
buses; each generator's internal node is joined to its terminal by :math:`1/(j x'_d)`;
:math:`E_i \\angle \\delta_i = V_t + j x'_d I` with :math:`I = \\overline{S/V_t}` from the
flow; Kron reduction to the 10 internal nodes gives :math:`Y = G + jB`. ``Pm`` is the
electrical power at the equilibrium, so ``f(x0) = 0`` to round-off.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from zubov_exp.systems.base import Box, System, xp_of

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
#: Stability notions: "resync" (the paper's: any equilibrium of the line counts, 2 pi
#: copies included) and "no_slip" (loss of synchronism at the first pole slip).
STABILITY_CHOICES = ("resync", "no_slip")


@dataclass(frozen=True)
class NE39Network:
    """Solved ``case39`` plus machine data: everything the model and the plots need.

    Attributes
    ----------
    bus_ids : (39,) int, bus numbers 1..39 (row ``k`` of the matrices is bus ``bus_ids[k]``).
    branches : (46, 2) int, from/to bus numbers.
    is_transformer : (46,) bool, branches with an off-nominal tap ratio field set.
    gen_buses : (10,) int, terminal bus of each machine (30..39).
    base_mva : system base (100).
    V : (39,) complex bus voltages of the solved flow (pu).
    S_load, S_gen : (39,) and (10,) complex powers (pu).
    Y_loaded : (39, 39) complex bus admittance matrix including the load admittances.
    H, xd : (10,) inertia (s) and transient reactance (pu), both on the system base.
    E_complex : (10,) complex internal EMFs :math:`E_i \\angle \\delta_i`.
    """

    bus_ids: np.ndarray
    branches: np.ndarray
    is_transformer: np.ndarray
    gen_buses: np.ndarray
    base_mva: float
    V: np.ndarray
    S_load: np.ndarray
    S_gen: np.ndarray
    Y_loaded: np.ndarray
    H: np.ndarray
    xd: np.ndarray
    E_complex: np.ndarray


def _andes_machine_data() -> tuple[np.ndarray, np.ndarray]:
    """``(H, xd)`` on the 100 MVA base for buses 30..39 from ANDES' ``ieee39_full.xlsx``."""
    import andes
    import openpyxl

    path = Path(andes.get_case("ieee39/ieee39_full.xlsx"))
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


def _readonly(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.flags.writeable = False


@functools.lru_cache(maxsize=1)
def build_network() -> NE39Network:
    """Solve ``case39`` with pypower and attach the machine data (cached, read-only)."""
    from pypower.api import case39, ppoption, runpf
    from pypower.ext2int import ext2int
    from pypower.makeYbus import makeYbus

    res, ok = runpf(case39(), ppoption(VERBOSE=0, OUT_ALL=0))
    if not ok:  # pragma: no cover
        raise RuntimeError("pypower power flow of case39 did not converge")
    bus, gen, branch = res["bus"], res["gen"], res["branch"]
    bus_ids = bus[:, 0].astype(int)
    if not np.array_equal(bus_ids, np.arange(1, 40)):  # pragma: no cover
        raise RuntimeError(f"case39 buses are expected to be 1..39 in order, got {bus_ids}")
    gen_buses = gen[:, 0].astype(int)
    if not np.array_equal(gen_buses, np.array(GEN_BUSES)):  # pragma: no cover
        raise RuntimeError(f"case39 generators expected at buses 30..39, got {gen_buses}")
    base = float(res["baseMVA"])
    internal = ext2int(res)
    Ybus = makeYbus(base, internal["bus"], internal["branch"])[0].toarray()

    V = bus[:, 7] * np.exp(1j * np.deg2rad(bus[:, 8]))
    S_load = (bus[:, 2] + 1j * bus[:, 3]) / base
    Y_loaded = Ybus.copy()
    Y_loaded[np.diag_indices(39)] += np.conj(S_load) / np.abs(V) ** 2

    H, xd = _andes_machine_data()
    S_gen = (gen[:, 1] + 1j * gen[:, 2]) / base
    Vt = V[gen_buses - 1]
    E_complex = Vt + 1j * xd * np.conj(S_gen / Vt)

    net = NE39Network(
        bus_ids=bus_ids,
        branches=branch[:, :2].astype(int),
        is_transformer=branch[:, 8] != 0,
        gen_buses=gen_buses,
        base_mva=base,
        V=V,
        S_load=S_load,
        S_gen=S_gen,
        Y_loaded=Y_loaded,
        H=H,
        xd=xd,
        E_complex=E_complex,
    )
    _readonly(*(getattr(net, k) for k in net.__dataclass_fields__ if k != "base_mva"))
    return net


@functools.lru_cache(maxsize=64)
def reduced_admittance(faulted_bus: int | None = None) -> np.ndarray:
    """Kron-reduced admittance :math:`Y = G + jB` among the 10 internal EMFs (cached).

    The 39 buses plus 10 internal nodes form :math:`Y_{aug}`; eliminating the buses gives
    :math:`Y = Y_{gg} - Y_{gb} Y_{bb}^{-1} Y_{bg}`. With ``faulted_bus`` (a bus number),
    that bus is shorted to ground (its voltage forced to 0) by deleting its row and column
    before the reduction: the fault-on network of a bolted three-phase fault.
    """
    net = build_network()
    n, m = len(net.bus_ids), N_MACHINES
    Y = np.zeros((n + m, n + m), dtype=complex)
    Y[:n, :n] = net.Y_loaded
    y = 1.0 / (1j * net.xd)
    for k, b in enumerate(net.gen_buses - 1):
        Y[b, b] += y[k]
        Y[n + k, n + k] += y[k]
        Y[b, n + k] -= y[k]
        Y[n + k, b] -= y[k]
    keep = np.ones(n, dtype=bool)
    if faulted_bus is not None:
        keep[int(faulted_bus) - 1] = False
    Ybb = Y[:n, :n][np.ix_(keep, keep)]
    Ybg = Y[:n, n:][keep]
    Ygb = Y[n:, :n][:, keep]
    Yr = Y[n:, n:] - Ygb @ np.linalg.solve(Ybb, Ybg)
    _readonly(Yr)
    return Yr


def _coupling(G: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The (20, 20) matrix ``K`` with ``[cE, sE] @ K = [B cE + G sE, G cE - B sE]`` (rows).

    Then :math:`P_{e,i} = E_i (s_i U_i + c_i V_i)` where ``[U, V] = [cE, sE] @ K``, because
    :math:`\\sin(\\delta_i - \\delta_j) = s_i c_j - c_i s_j` and
    :math:`\\cos(\\delta_i - \\delta_j) = c_i c_j + s_i s_j`; the ``j = i`` term gives
    :math:`E_i^2 G_{ii}`. No ``(N, 10, 10)`` array is formed.
    """
    m = G.shape[0]
    K = np.empty((2 * m, 2 * m))  # np.block([[B.T, G.T], [G.T, -B.T]]), without its overhead
    K[:m, :m], K[:m, m:], K[m:, :m], K[m:, m:] = B.T, G.T, G.T, -B.T
    return K


def swing_params(E, Pm, H, D, G, B) -> dict[str, np.ndarray]:
    """Precomputed numpy arrays for :func:`swing_rhs`."""
    return {"E": np.asarray(E, float), "Pm": np.asarray(Pm, float),
            "c": OMEGA0 / (2.0 * np.asarray(H, float)), "Dn": np.asarray(D, float) / OMEGA0,
            "K": _coupling(np.asarray(G, float), np.asarray(B, float))}


def swing_rhs(x, p: dict[str, Any], xp=np):
    """Vectorised swing equations: ``(..., 2m) -> (..., 2m)``, interleaved order, for the
    ``m`` machines of ``p`` (NE39: 10; several networks side by side: their machines, with
    a block-diagonal ``G`` and ``B``)."""
    m = p["E"].shape[-1]
    w, d = x[..., 0::2], x[..., 1::2]
    s, c = xp.sin(d), xp.cos(d)
    cat = np.concatenate if xp is np else xp.cat
    UV = cat([c * p["E"], s * p["E"]], -1) @ p["K"]
    Pe = p["E"] * (s * UV[..., :m] + c * UV[..., m:])
    dw = w - OMEGA0
    wdot = p["c"] * (p["Pm"] - p["Dn"] * dw - Pe)
    return xp.stack([wdot, dw], -1).reshape(x.shape)


def electrical_power(delta: np.ndarray, E: np.ndarray, G: np.ndarray, B: np.ndarray) -> np.ndarray:
    """:math:`P_{e,i} = \\sum_j E_i E_j [G_{ij}\\cos(\\delta_i-\\delta_j) + B_{ij}\\sin(\\delta_i-\\delta_j)]`."""
    Ec = E * np.exp(1j * np.asarray(delta, float))
    return np.real(Ec * np.conj((G + 1j * B) @ Ec))


def _as_kind(a, like):
    """``a`` as an array of ``like``'s kind (numpy, or torch on its device and dtype)."""
    xp = xp_of(like)
    if xp is np:
        return np.asarray(a, dtype=np.float64)
    return xp.as_tensor(a, dtype=like.dtype, device=like.device)


def coi_angle(delta, H):
    """Inertia-weighted centre of angle :math:`\\delta_{coi} = \\sum_i H_i \\delta_i / \\sum_i H_i`.

    ``delta``: ``(..., m)`` machine angles (numpy or torch), ``H``: ``(m,)`` inertias.
    Returns ``(...)``.
    """
    w = _as_kind(H, delta)
    return (delta * w).sum(-1) / w.sum()


def coi_relative(delta, H):
    """Angles measured from the centre of angle: ``delta - coi_angle(delta, H)``, ``(..., m)``."""
    return delta - coi_angle(delta, H)[..., None]


def angle_drift(x, H, delta_eq):
    """COI-relative angles of the states ``x`` minus those of the equilibrium, ``(..., m)``.

    ``x``: ``(..., 2m)`` states in the interleaved order ``[omega_1, delta_1, ...]``,
    angles unwrapped; ``delta_eq``: ``(m,)`` equilibrium angles. Invariant under a common
    shift of all angles (the COI removes it), so it is zero on the whole equilibrium line.
    """
    return coi_relative(x[..., 1::2] - _as_kind(delta_eq, x), H)


def pole_slipped(x, H, delta_eq, limit: float = 2.0 * np.pi):
    """The time-domain loss-of-synchronism test: some COI-relative angle has drifted more
    than ``limit`` (default :math:`2\\pi`) from its equilibrium value. Bool ``(...)`` mask."""
    a = abs(angle_drift(x, H, delta_eq))
    return (a.max(-1) if xp_of(x) is np else a.amax(-1)) > limit


def coi_drift_matrix(H) -> np.ndarray:
    """``Q`` with ``angle_drift(x, H, d_eq) = (x[..., 1::2] - d_eq) @ Q``: ``Q = I - w 1^T``,
    ``w = H / sum(H)`` (``(m, m)``; its null space is the common shift)."""
    H = np.asarray(H, dtype=np.float64).reshape(-1)
    return np.eye(H.size) - (H / H.sum())[:, None]


def _check_D(D: Any) -> np.ndarray:
    try:
        arr = np.asarray(D, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"ne39: D must be a number or a list of {N_MACHINES} numbers, got {D!r}") from None
    if arr.size == 1:
        arr = np.full(N_MACHINES, arr[0])
    if arr.size != N_MACHINES:
        raise ValueError(
            f"ne39: D must be a scalar or a list of {N_MACHINES} values, got {arr.size} "
            f"values: {D!r}"
        )
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"ne39: damping D must be finite and >= 0, got D={D!r}")
    return arr


class NE39(System):
    """The 10-machine 39-bus New England system, classical model, 20 states.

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
        self.stability = stability
        self.D = _check_D(D)
        self.network = net = build_network()
        Yr = reduced_admittance(None)
        self.G, self.B = Yr.real.copy(), Yr.imag.copy()
        self.H = net.H.copy()
        self.xd = net.xd.copy()
        self.E = np.abs(net.E_complex)
        self.omega0 = OMEGA0
        self.bus_ids = net.bus_ids.copy()
        self.gen_buses = net.gen_buses.copy()
        self.equilibrium_choice = equilibrium
        if equilibrium == "powerflow":
            self.delta0 = np.angle(net.E_complex)
        else:
            self.delta0 = PAPER_DELTA0.copy()
        self.Pm = electrical_power(self.delta0, self.E, self.G, self.B)
        x0 = np.empty(2 * N_MACHINES)
        x0[0::2], x0[1::2] = OMEGA0, self.delta0
        half = np.tile([1.5, 0.4 * np.pi], N_MACHINES)
        names = [f"{v}_{i}" for i in range(1, N_MACHINES + 1) for v in ("omega", "delta")]
        super().__init__(names, x0, Box(x0 - half, x0 + half))
        self._params = {None: swing_params(self.E, self.Pm, self.H, self.D, self.G, self.B)}

    def params_for(self, x) -> dict[str, Any]:
        """The swing parameters as arrays of ``x``'s kind (torch: cached per device, dtype)."""
        xp = xp_of(x)
        if xp is np:
            return self._params[None]
        key = (x.device, x.dtype)
        p = self._params.get(key)
        if p is None:
            p = {k: xp.as_tensor(v, dtype=x.dtype, device=x.device)
                 for k, v in self._params[None].items()}
            self._params[key] = p
        return p

    def f(self, x):
        """Swing equations, batched ``(N, 20) -> (N, 20)`` (numpy or torch)."""
        xp = xp_of(x)
        return swing_rhs(x, self.params_for(x), xp)

    def W(self, x):
        """``resync``: :math:`W(x) = f(x)^\\top f(x) / 1000` (zero on every equilibrium);
        ``no_slip``: :math:`|J (x - x_e)|^2 / 1000` (zero only on the equilibrium line)."""
        if self.stability != "resync":
            return self._W_no_slip(x)
        F = self.f(x)
        return (F * F).sum(-1) / 1000.0

    def f_and_W(self, x):
        F = self.f(x)
        if self.stability != "resync":
            return F, self._W_no_slip(x)
        return F, (F * F).sum(-1) / 1000.0

    def _stability_arrays(self, x) -> dict[str, Any]:
        """``no_slip`` arrays of ``x``'s kind: ``JT`` (``J(x_e)^T``), ``xe``, and ``A``, ``b``
        with ``angle_drift(x) = x @ A - b`` (torch: cached per device and dtype)."""
        cache = self.__dict__.setdefault("_stab_cache", {})
        if None not in cache:
            m = self.dim // 2
            Q = coi_drift_matrix(self.H)
            A = np.zeros((self.dim, m))
            A[1::2] = Q
            cache[None] = {"JT": self.jacobian(self.equilibrium).T.copy(), "xe": self.equilibrium,
                           "A": A, "b": self.equilibrium[1::2] @ Q}
        xp = xp_of(x)
        if xp is np:
            return cache[None]
        key = (x.device, x.dtype)
        if key not in cache:
            cache[key] = {k: xp.as_tensor(v, dtype=x.dtype, device=x.device)
                          for k, v in cache[None].items()}
        return cache[key]

    def _W_no_slip(self, x):
        a = self._stability_arrays(x)
        Je = (x - a["xe"]) @ a["JT"]
        return (Je * Je).sum(-1) / 1000.0

    def _pole_slip(self, x):
        """Bool mask: :func:`pole_slipped` as one matrix product (the solvers' hot loop)."""
        a = self._stability_arrays(x)
        r = abs(x @ a["A"] - a["b"])
        return (r.max(-1) if xp_of(x) is np else r.amax(-1)) > 2.0 * np.pi

    def unstable_event(self):
        """``no_slip``: the pole-slip test (see the class docstring); ``resync``: none."""
        return self._pole_slip if self.stability == "no_slip" else None

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """Analytic Jacobian :math:`\\partial f / \\partial x` at one state, ``(20, 20)``.

        With :math:`d_{ij} = \\delta_i - \\delta_j`,
        :math:`\\partial P_{e,i}/\\partial \\delta_j = E_i E_j (G_{ij} \\sin d_{ij}
        - B_{ij} \\cos d_{ij})` for :math:`j \\ne i` and
        :math:`\\partial P_{e,i}/\\partial \\delta_i = -\\sum_{j \\ne i}` of the same terms.
        """
        x = np.asarray(x, dtype=np.float64).reshape(-1)
        if x.size != self.dim:
            raise ValueError(f"ne39.jacobian: x must have {self.dim} entries, got {x.size}")
        d = x[1::2]
        dij = d[:, None] - d[None, :]
        EE = self.E[:, None] * self.E[None, :]
        dP = EE * (self.G * np.sin(dij) - self.B * np.cos(dij))
        np.fill_diagonal(dP, 0.0)
        dP[np.diag_indices(N_MACHINES)] = -dP.sum(axis=1)
        c = OMEGA0 / (2.0 * self.H)
        J = np.zeros((self.dim, self.dim))
        iw, idl = np.arange(0, self.dim, 2), np.arange(1, self.dim, 2)
        J[np.ix_(iw, idl)] = -c[:, None] * dP
        J[iw, iw] = -c * self.D / OMEGA0
        J[idl, iw] = 1.0
        return J

    def describe(self) -> dict:
        out = super().describe()
        out.update(D=self.D.tolist(), equilibrium_choice=self.equilibrium_choice,
                   H=self.H.tolist(), Pm=self.Pm.tolist(), E=self.E.tolist())
        if self.stability != "resync":  # the default keeps every existing data-set key
            out["stability"] = self.stability
        return out
