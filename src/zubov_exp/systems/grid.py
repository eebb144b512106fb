"""Any power grid from a case file: the classical-model swing system of its machines.

Equations, for machines :math:`i = 1, \\dots, m` (those of
:mod:`zubov_exp.systems.ne39` for any ``m`` and any rated frequency :math:`f_n`):

.. math::

    \\dot\\omega_i = \\frac{\\omega_0}{2 H_i}\\Big( P_{m,i} - D_i \\frac{\\omega_i - \\omega_0}{\\omega_0}
        - P_{e,i}(\\delta)\\Big), \\qquad \\dot\\delta_i = \\omega_i - \\omega_0,
    \\qquad \\omega_0 = 2\\pi f_n,

state ``x = [omega_1, delta_1, ..., omega_m, delta_m]`` in rad/s and rad, machines in the
order of the case's generator table; ``H`` in s, ``D`` in pu power per pu speed and the
network on the case's system base (100 MVA in every shipped case).

How a case becomes that system (:func:`build_network`, :func:`kron_reduce`):

1. **Power flow.** Every case is written as a MATPOWER case (``ppc``) and solved with
   pypower's Newton ``runpf``, and its bus admittance matrix is pypower's ``makeYbus``.
   One solver for all grids because NE39's shipped numbers come from exactly that code
   (so they stay bit for bit), because pypower is pure Python and loads in a fraction of
   a second (ANDES's first ``load`` in a process generates and compiles its equations,
   seconds), and because ANDES's static data map onto MATPOWER's: its ``Line`` is the
   MATPOWER branch with series impedance ``(r + 1e-8) + j (x + 1e-8)`` (the offset of
   ``andes/models/line/line.py``, added here), its ``PV``/``Slack`` are generators with
   voltage set points, its ``PQ`` loads (constant power in the power flow) and ``Shunt``
   bus shunts. Every quantity is converted to the system base the way ANDES does
   (impedances by :math:`(V_n^2/S_n) / (V_b^2/S_b)`); the ANDES check
   (:mod:`zubov_exp.studies.andes_check`) compares the result with ANDES's own flow.
   ``network: "pypower:case39"`` takes a pypower case as it is,
   ``network: "andes:wecc/wecc_gencls.xlsx"`` a case of ANDES's library (or a path).
2. **Loads** become constant admittances :math:`y = (P - jQ)/|V|^2` at their buses.
3. **Machines**: each generator's internal node is joined to its terminal by
   :math:`1/(j x'_d)` (armature resistance neglected, as in the classical model);
   :math:`E_i \\angle \\delta_i = V_t + j x'_d \\overline{S_i / V_t}` from the flow.
   ANDES cases give ``M`` (= 2H), ``D`` and ``xd1`` on the machine rating ``Sn``
   (sheets ``GENCLS`` and ``GENROU``, a GENROU taken as classical from these three); on
   the system base :math:`H = M S_n / 200`, :math:`D = D S_n / 100`,
   :math:`x'_d = x_{d1} \\cdot 100 / S_n` (``andes/models/synchronous/genbase.py``).
   A pypower case has no machine data: the config gives them (``machines``).
4. **Kron reduction** of the buses onto the ``m`` internal nodes gives :math:`Y = G + jB`
   (:func:`kron_reduce`, the one implementation; the fault-on network deletes the faulted
   bus and a post-fault network subtracts the tripped branch's stamp before it).
   :math:`P_m` is the electrical power at the equilibrium, so :math:`f(x_e) = 0` to
   round-off.

The equilibrium set is a line (a common shift of all angles leaves ``f`` unchanged);
see :class:`SwingGrid` for the two stability notions.
"""

from __future__ import annotations

import copy
import functools
import json
import numbers
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from zubov_exp.systems.base import Box, System, key_floats, xp_of

#: Stability notions: "resync" (the paper's: any equilibrium of the line counts, 2 pi
#: copies included) and "no_slip" (loss of synchronism at the first pole slip).
STABILITY_CHOICES = ("resync", "no_slip")
#: Default half-widths of the region R per machine: speed (rad/s) and angle (rad).
REGION_OMEGA, REGION_DELTA = 1.5, 0.4 * np.pi
#: The rated speed the compiled fault-on kernel (transient/swing_kernel.py) is built for.
OMEGA0_KERNEL = 120.0 * np.pi
#: ANDES's line admittance 1 / ((r + 1e-8) + j (x + 1e-8)) (andes/models/line/line.py).
ANDES_LINE_OFFSET = 1e-8


# ----------------------------------------------------------------------------- the network

@dataclass(frozen=True)
class GridNetwork:
    """A solved case plus machine data: everything the model, the faults and the plots need.

    Attributes
    ----------
    bus_ids : (n,) int, bus numbers of the case (row ``k`` of the matrices is bus ``bus_ids[k]``).
    branches : (l, 2) int, from/to bus numbers, in the case's branch order.
    is_transformer : (l,) bool, branches with an off-nominal tap ratio or a phase shift.
    gen_buses : (m,) int, terminal bus of each machine.
    base_mva : system base.
    V : (n,) complex bus voltages of the solved flow (pu).
    S_load, S_gen : (n,) and (m,) complex powers (pu).
    Y_loaded : (n, n) complex bus admittance matrix including the load admittances.
    H, xd : (m,) inertia (s) and transient reactance (pu), both on the system base.
    E_complex : (m,) complex internal EMFs :math:`E_i \\angle \\delta_i`.
    D_case : (m,) damping of the case on the system base (NaN where it has none).
    frequency : rated frequency of the case (Hz), NaN where it gives none.
    case : (base, bus, branch) of the case in pypower's internal numbering (branch stamps).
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
    D_case: np.ndarray = None
    frequency: float = float("nan")
    case: tuple = field(default=None, repr=False, compare=False)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def bus_rows(self) -> dict[int, int]:
        """Bus number -> row of the matrices."""
        if "rows" not in self._cache:
            self._cache["rows"] = {int(b): k for k, b in enumerate(self.bus_ids)}
        return self._cache["rows"]

    @property
    def gen_rows(self) -> np.ndarray:
        """Row of each machine's terminal bus."""
        rows = self.bus_rows
        return np.array([rows[int(b)] for b in self.gen_buses], dtype=np.int64)


def _readonly(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.flags.writeable = False


def solve_network(ppc: dict, H, xd, *, D_case=None, frequency: float = float("nan"),
                  what: str = "grid") -> GridNetwork:
    """Solve the MATPOWER case ``ppc`` with pypower and attach the machine data
    (``H``, ``xd`` per generator row of ``ppc``, on the system base); read-only result."""
    from pypower.api import ppoption, runpf
    from pypower.ext2int import ext2int
    from pypower.makeYbus import makeYbus

    # float tables: some pypower cases (case9) hold ints, and runpf writes its results into
    # the case's arrays (71.64 MW would come back as 71)
    ppc = {k: (np.array(v, dtype=np.float64) if isinstance(v, np.ndarray) else v)
           for k, v in ppc.items()}
    res, ok = runpf(ppc, ppoption(VERBOSE=0, OUT_ALL=0))
    if not ok:
        raise RuntimeError(f"{what}: pypower's power flow did not converge")
    bus, gen, branch = res["bus"], res["gen"], res["branch"]
    bus_ids = bus[:, 0].astype(int)
    gen_buses = gen[:, 0].astype(int)
    base = float(res["baseMVA"])
    internal = ext2int(res)
    n = len(bus_ids)
    Ybus = makeYbus(base, internal["bus"], internal["branch"])[0].toarray()

    V = bus[:, 7] * np.exp(1j * np.deg2rad(bus[:, 8]))
    S_load = (bus[:, 2] + 1j * bus[:, 3]) / base
    Y_loaded = Ybus.copy()
    Y_loaded[np.diag_indices(n)] += np.conj(S_load) / np.abs(V) ** 2

    H, xd = np.asarray(H, dtype=np.float64), np.asarray(xd, dtype=np.float64)
    if H.shape != (len(gen_buses),) or xd.shape != H.shape:
        raise ValueError(f"{what}: {len(gen_buses)} generators in the case, but {H.size} "
                         f"inertias and {xd.size} transient reactances")
    S_gen = (gen[:, 1] + 1j * gen[:, 2]) / base
    rows = {int(b): k for k, b in enumerate(bus_ids)}
    Vt = V[[rows[int(b)] for b in gen_buses]]
    E_complex = Vt + 1j * xd * np.conj(S_gen / Vt)

    case_int = ext2int(ppc)
    bus_i, branch_i = case_int["bus"].copy(), case_int["branch"].copy()
    if len(branch_i) != len(branch):  # pragma: no cover - out-of-service rows are left out
        raise RuntimeError(f"{what}: internal branch table differs from the solved case's")
    _readonly(bus_i, branch_i)
    D = (np.full(len(gen_buses), np.nan) if D_case is None
         else np.asarray(D_case, dtype=np.float64).copy())
    net = GridNetwork(
        bus_ids=bus_ids, branches=branch[:, :2].astype(int), is_transformer=branch[:, 8] != 0,
        gen_buses=gen_buses, base_mva=base, V=V, S_load=S_load, S_gen=S_gen,
        Y_loaded=Y_loaded, H=H.copy(), xd=xd.copy(), E_complex=E_complex, D_case=D,
        frequency=float(frequency), case=(float(case_int["baseMVA"]), bus_i, branch_i))
    _readonly(*(getattr(net, k) for k in ("bus_ids", "branches", "is_transformer", "gen_buses",
                                          "V", "S_load", "S_gen", "Y_loaded", "H", "xd",
                                          "E_complex", "D_case")))
    return net


def branch_stamp(net: GridNetwork, index: int) -> np.ndarray:
    """The ``(n, n)`` stamp of branch ``index`` (row of the case's branch table) in ``Y_bus``.

    Built by pypower's ``makeYbus`` from that one branch (series admittance, line charging,
    tap ratio and phase shift) with the bus shunts zeroed, so ``Y_bus - stamp`` is the bus
    admittance matrix of the network without the branch. Cached per network, read-only.
    """
    key = ("stamp", int(index))
    if key not in net._cache:
        from pypower.idx_bus import BS, GS
        from pypower.makeYbus import makeYbus

        base, bus, branch = net.case
        bus = bus.copy()
        bus[:, [GS, BS]] = 0.0
        Y = makeYbus(base, bus, branch[[int(index)]])[0].toarray()
        Y.flags.writeable = False
        net._cache[key] = Y
    return net._cache[key]


def kron_reduce(net: GridNetwork, faulted_bus: int | None = None,
                tripped_branch: int | None = None) -> np.ndarray:
    """Kron-reduced admittance :math:`Y = G + jB` among the ``m`` internal EMFs (cached).

    The ``n`` buses plus ``m`` internal nodes form :math:`Y_{aug}`; eliminating the buses
    gives :math:`Y = Y_{gg} - Y_{gb} Y_{bb}^{-1} Y_{bg}`. With ``faulted_bus`` (a bus
    number), that bus is shorted to ground (its voltage forced to 0) by deleting its row and
    column before the reduction: the fault-on network of a bolted three-phase fault. With
    ``tripped_branch`` (a row of the branch table) that branch's stamp
    (:func:`branch_stamp`) is taken out of the bus block first. The one Kron reduction of
    the package: the pre-fault, fault-on and post-fault systems all come from here.
    """
    key = ("kron", None if faulted_bus is None else int(faulted_bus),
           None if tripped_branch is None else int(tripped_branch))
    if key in net._cache:
        return net._cache[key]
    n, m = len(net.bus_ids), len(net.gen_buses)
    Y = np.zeros((n + m, n + m), dtype=complex)
    Y[:n, :n] = net.Y_loaded
    if tripped_branch is not None:
        Y[:n, :n] -= branch_stamp(net, int(tripped_branch))
    y = 1.0 / (1j * net.xd)
    for k, b in enumerate(net.gen_rows):
        Y[b, b] += y[k]
        Y[n + k, n + k] += y[k]
        Y[b, n + k] -= y[k]
        Y[n + k, b] -= y[k]
    keep = np.ones(n, dtype=bool)
    if faulted_bus is not None:
        keep[net.bus_rows[int(faulted_bus)]] = False
    Ybb = Y[:n, :n][np.ix_(keep, keep)]
    Ybg = Y[:n, n:][keep]
    Ygb = Y[n:, :n][:, keep]
    Yr = Y[n:, n:] - Ygb @ np.linalg.solve(Ybb, Ybg)
    _readonly(Yr)
    net._cache[key] = Yr
    return Yr


# ------------------------------------------------------------------------ reading the cases

def _pypower_case(name: str) -> dict:
    import pypower.api

    fn = getattr(pypower.api, name, None)
    if not name.startswith("case") or not callable(fn):
        raise ValueError(f"network 'pypower:{name}': no such pypower case (e.g. case9, case14, "
                         f"case39)")
    return fn()


def andes_cases_folder() -> Path:
    """ANDES's case library (``andes/cases``), found without importing ANDES (whose import
    costs seconds)."""
    import importlib.util

    spec = importlib.util.find_spec("andes")
    if spec is None or not spec.submodule_search_locations:  # pragma: no cover
        raise ValueError("ANDES is not installed; its case library is needed for 'andes:' cases")
    return Path(list(spec.submodule_search_locations)[0]) / "cases"


def andes_case_path(case: str) -> Path:
    """An ANDES case: a path on disk, or a file of ANDES's case library
    (``kundur/kundur_full.xlsx``)."""
    p = Path(case).expanduser()
    if p.is_file():
        return p
    root = andes_cases_folder()
    p = root / case
    if not p.is_file():
        raise ValueError(f"network 'andes:{case}': no such file on disk or in ANDES's case "
                         f"library ({root})")
    return p


def _sheets(path: Path, names) -> dict[str, list[dict]]:
    """Rows of the named sheets of an ANDES xlsx case as dicts (in-service rows only)."""
    import openpyxl

    if path.suffix.lower() != ".xlsx":
        raise ValueError(f"network 'andes:{path}': only ANDES's xlsx format is read, got "
                         f"{path.suffix!r}")
    wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    try:
        out = {}
        for name in names:
            if name not in wb.sheetnames:
                out[name] = []
                continue
            rows = list(wb[name].iter_rows(values_only=True))
            header = list(rows[0]) if rows else []
            recs = [dict(zip(header, r)) for r in rows[1:] if any(v is not None for v in r)]
            out[name] = [r for r in recs if r.get("u", 1) in (1, 1.0, None)]
        return out
    finally:
        wb.close()


def _num(rec: dict, key: str, default: float = 0.0) -> float:
    v = rec.get(key)
    return default if v is None else float(v)


def andes_case(case: str, base_mva: float = 100.0) -> tuple[dict, dict]:
    """An ANDES xlsx case as a MATPOWER case ``ppc`` and its machine table.

    Returns ``(ppc, machines)`` with ``machines`` holding ``H``, ``xd``, ``D`` (system base),
    ``frequency``, ``model`` (``GENCLS``/``GENROU``) and ``idx`` per machine, in the order
    of the generator rows of ``ppc`` (the case's static generators, by their ``idx``).
    """
    path = andes_case_path(case)
    s = _sheets(path, ("Bus", "PQ", "PV", "Slack", "Shunt", "Line", "GENCLS", "GENROU"))
    what = f"network 'andes:{case}'"
    if not s["Bus"] or not s["Line"] or not s["Slack"]:
        raise ValueError(f"{what}: needs sheets Bus, Line and Slack with rows")
    Vb = {int(b["idx"]): _num(b, "Vn", 1.0) for b in s["Bus"]}
    bus, row = _andes_buses(s, Vb, base_mva)
    branch = _andes_branches(s["Line"], Vb, base_mva, what)
    gen, table = _andes_machines(s, bus, row, Vb, base_mva, what)
    ppc = {"version": "2", "baseMVA": float(base_mva), "bus": bus, "gen": gen, "branch": branch}
    return ppc, table


def _andes_buses(s: dict, Vb: dict, base_mva: float) -> tuple[np.ndarray, dict]:
    """The MATPOWER bus matrix of the case's sheets ``s`` (loads from PQ, shunts from Shunt;
    every bus of type PQ until :func:`_andes_machines` marks the generator buses) and the
    row of each bus number."""
    ids = list(Vb)
    bus = np.zeros((len(ids), 13))
    row = {b: k for k, b in enumerate(ids)}
    for k, b in enumerate(s["Bus"]):
        bus[k, [0, 1, 6, 7, 8, 9, 10, 11, 12]] = [
            int(b["idx"]), 1, 1, _num(b, "v0", 1.0), np.rad2deg(_num(b, "a0")), Vb[ids[k]], 1,
            _num(b, "vmax", 1.1), _num(b, "vmin", 0.9)]
    for q in s["PQ"]:
        r = row[int(q["bus"])]
        bus[r, 2] += _num(q, "p0") * base_mva
        bus[r, 3] += _num(q, "q0") * base_mva
    for sh in s["Shunt"]:
        b = int(sh["bus"])
        scale = _admittance_scale(_num(sh, "Sn", base_mva), _num(sh, "Vn", Vb[b]), Vb[b],
                                  base_mva)
        bus[row[b], 4] += _num(sh, "g") * scale * base_mva
        bus[row[b], 5] += _num(sh, "b") * scale * base_mva
    return bus, row


def _andes_branches(lines: list, Vb: dict, base_mva: float, what: str) -> np.ndarray:
    """The MATPOWER branch matrix of the Line sheet's rows (system base; a line with
    conductances ``g``, ``b1``, ``b2``, ``g1``, ``g2`` is refused)."""
    branch = np.zeros((len(lines), 13))
    for k, ln in enumerate(lines):
        for key in ("g", "b1", "b2", "g1", "g2"):
            if _num(ln, key) != 0.0:
                raise ValueError(f"{what}: line {ln.get('idx')!r} has {key} = {ln[key]}; only "
                                 f"lines with r, x, b, tap and phi are read")
        b1 = int(ln["bus1"])
        z = 1.0 / _admittance_scale(_num(ln, "Sn", base_mva), _num(ln, "Vn1", Vb[b1]), Vb[b1],
                                    base_mva)
        tap, phi = _num(ln, "tap", 1.0), _num(ln, "phi")
        transformer = tap != 1.0 or phi != 0.0
        branch[k, :11] = [b1, int(ln["bus2"]), (_num(ln, "r") + ANDES_LINE_OFFSET) * z,
                          (_num(ln, "x") + ANDES_LINE_OFFSET) * z, _num(ln, "b") / z, 0, 0, 0,
                          tap if transformer else 0.0, np.rad2deg(phi), 1]
        branch[k, 11:] = [-360, 360]
    return branch


def _andes_machines(s: dict, bus: np.ndarray, row: dict, Vb: dict, base_mva: float,
                    what: str) -> tuple[np.ndarray, dict]:
    """The MATPOWER gen matrix of the static generators (Slack, PV; by ``idx``) and the
    machine table of their GENCLS/GENROU machines (system base); marks the slack bus (type
    3, its voltage) and the PV buses (type 2) in ``bus``."""
    dyn = [("GENCLS", r) for r in s["GENCLS"]] + [("GENROU", r) for r in s["GENROU"]]
    by_gen = {}
    for model, r in dyn:
        g = r.get("gen")
        if g in by_gen:
            raise ValueError(f"{what}: static generator {g!r} has two machines")
        by_gen[g] = (model, r)
    statics = [("Slack", g) for g in s["Slack"]] + [("PV", g) for g in s["PV"]]
    missing = [g["idx"] for _, g in statics if g["idx"] not in by_gen]
    if missing:
        raise ValueError(f"{what}: static generator(s) {missing} have no GENCLS/GENROU machine "
                         f"(a classical model needs each machine's M, D and xd1)")
    statics.sort(key=lambda kg: _order_key(kg[1]["idx"]))
    gen = np.zeros((len(statics), 21))
    table = {k: [] for k in ("H", "xd", "D", "frequency", "model", "idx")}
    for k, (kind, g) in enumerate(statics):
        b = int(g["bus"])
        if kind == "Slack":
            bus[row[b], 1] = 3
            bus[row[b], 7], bus[row[b], 8] = _num(g, "v0", 1.0), np.rad2deg(_num(g, "a0"))
        elif bus[row[b], 1] != 3:
            bus[row[b], 1] = 2
        gen[k, :10] = [b, _num(g, "p0") * base_mva, _num(g, "q0") * base_mva, 9999, -9999,
                       _num(g, "v0", 1.0), _num(g, "Sn", base_mva), 1, 9999, -9999]
        model, r = by_gen[g["idx"]]
        if int(r["bus"]) != b:
            raise ValueError(f"{what}: machine {r.get('idx')!r} sits at bus {r['bus']}, its "
                             f"generator {g['idx']!r} at bus {b}")
        Sn = _num(r, "Sn", base_mva)
        zscale = 1.0 / _admittance_scale(Sn, _num(r, "Vn", Vb[b]), Vb[b], base_mva)
        table["H"].append(_num(r, "M") * Sn / (2.0 * base_mva))
        table["D"].append(_num(r, "D") * Sn / base_mva)
        table["xd"].append(_num(r, "xd1") * zscale)
        table["frequency"].append(_num(r, "fn", 60.0))
        table["model"].append(model)
        table["idx"].append(r.get("idx"))
    return gen, table


def _order_key(idx):
    return (0, float(idx), "") if isinstance(idx, numbers.Real) else (1, 0.0, str(idx))


def _admittance_scale(Sn: float, Vn: float, Vb: float, Sb: float) -> float:
    """Factor taking an admittance in pu of the device base (Sn, Vn) to the system base
    (Sb, Vb): :math:`(S_n / V_n^2) / (S_b / V_b^2)`; impedances take its inverse."""
    return (Sn / Vn ** 2) / (Sb / Vb ** 2)


@functools.lru_cache(maxsize=32)
def _network_cached(network: str, machines_json: str) -> GridNetwork:
    return _build_network(network, json.loads(machines_json))


def _build_network(network: str, machines: dict | None) -> GridNetwork:
    if not isinstance(network, str) or ":" not in network:
        raise ValueError(f"network must be 'pypower:<case>' or 'andes:<case file>', got "
                         f"{network!r}")
    kind, case = network.split(":", 1)
    if kind == "pypower":
        ppc = _pypower_case(case)
        if not machines or "H" not in machines or "xd" not in machines:
            raise ValueError(f"network {network!r}: a pypower case has no machine data; give "
                             f"machines: {{H: [...], xd: [...]}} (system base)")
        D = machines.get("D")
        return solve_network(ppc, machines["H"], machines["xd"],
                             D_case=None if D is None else np.broadcast_to(
                                 np.asarray(D, dtype=np.float64), (len(ppc["gen"]),)),
                             frequency=float(machines.get("frequency", np.nan)), what=network)
    if kind == "andes":
        if machines:
            raise ValueError(f"network {network!r}: the machines come from the case's GENCLS/"
                             f"GENROU sheets; machines must be empty, got {machines!r}")
        ppc, t = andes_case(case)
        fn = set(t["frequency"])
        if len(fn) != 1:
            raise ValueError(f"network {network!r}: machines of different rated frequencies "
                             f"{sorted(fn)}")
        return solve_network(ppc, t["H"], t["xd"], D_case=t["D"], frequency=fn.pop(),
                             what=network)
    raise ValueError(f"network must be 'pypower:<case>' or 'andes:<case file>', got {network!r}")


def build_network(network: str, machines: dict | None = None) -> GridNetwork:
    """Solve the case ``network`` with ``machines`` (cached per case, read-only)."""
    try:
        key = json.dumps(machines or {}, sort_keys=True)
    except TypeError:
        raise ValueError(f"machines must be a mapping of numbers and lists, got "
                         f"{machines!r}") from None
    return _network_cached(str(network), key)


# --------------------------------------------------------------------------- the equations

def _coupling(G: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The (2m, 2m) matrix ``K`` with ``[cE, sE] @ K = [B cE + G sE, G cE - B sE]`` (rows).

    Then :math:`P_{e,i} = E_i (s_i U_i + c_i V_i)` where ``[U, V] = [cE, sE] @ K``, because
    :math:`\\sin(\\delta_i - \\delta_j) = s_i c_j - c_i s_j` and
    :math:`\\cos(\\delta_i - \\delta_j) = c_i c_j + s_i s_j`; the ``j = i`` term gives
    :math:`E_i^2 G_{ii}`. No ``(N, m, m)`` array is formed.
    """
    m = G.shape[0]
    K = np.empty((2 * m, 2 * m))  # np.block([[B.T, G.T], [G.T, -B.T]]), without its overhead
    K[:m, :m], K[:m, m:], K[m:, :m], K[m:, m:] = B.T, G.T, G.T, -B.T
    return K


def swing_params(E, Pm, H, D, G, B, omega0: float = 120.0 * np.pi) -> dict[str, Any]:
    """Precomputed numpy arrays for :func:`swing_rhs` (``w0``: the rated speed, a float)."""
    omega0 = float(omega0)
    return {"E": np.asarray(E, float), "Pm": np.asarray(Pm, float),
            "c": omega0 / (2.0 * np.asarray(H, float)), "Dn": np.asarray(D, float) / omega0,
            "K": _coupling(np.asarray(G, float), np.asarray(B, float)), "w0": omega0}


def swing_rhs(x, p: dict[str, Any], xp=np):
    """Vectorised swing equations: ``(..., 2m) -> (..., 2m)``, interleaved order, for the
    ``m`` machines of ``p`` (several networks side by side: their machines, with a
    block-diagonal ``G`` and ``B``)."""
    m = p["E"].shape[-1]
    w, d = x[..., 0::2], x[..., 1::2]
    s, c = xp.sin(d), xp.cos(d)
    cat = np.concatenate if xp is np else xp.cat
    UV = cat([c * p["E"], s * p["E"]], -1) @ p["K"]
    Pe = p["E"] * (s * UV[..., :m] + c * UV[..., m:])
    dw = w - p["w0"]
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


def per_machine(value: Any, m: int, what: str, name: str, *, positive: bool = False) -> np.ndarray:
    """``value`` (a number or a list of ``m``) as an ``(m,)`` float array; one-line errors."""
    try:
        arr = np.asarray(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: {what} must be a number or a list of {m} numbers, got "
                         f"{value!r}") from None
    if arr.size == 1:
        arr = np.full(m, arr[0])
    if arr.size != m:
        raise ValueError(f"{name}: {what} must be a scalar or a list of {m} values, got "
                         f"{arr.size} values: {value!r}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or (positive and np.any(arr <= 0)):
        label = "damping D" if what == "D" else what
        raise ValueError(f"{name}: {label} must be finite and {'> 0' if positive else '>= 0'}, "
                         f"got {what}={value!r}")
    return arr


# ------------------------------------------------------------------------------ the system

class SwingGrid(System):
    """The classical-model swing system of a grid from a case file, ``2m`` states.

    Parameters
    ----------
    network : str
        ``"pypower:<case>"`` (a pypower case, e.g. ``pypower:case9``) or
        ``"andes:<case file>"`` (ANDES's xlsx format; a file of its case library such as
        ``wecc/wecc_gencls.xlsx``, or a path). See the module docstring.
    machines : dict, optional
        For a pypower case (which has none): ``H`` (s) and ``xd`` (x'_d, pu), lists in the
        order of the case's generator table, on the system base; optionally ``D`` and
        ``frequency`` (Hz). Empty for an ANDES case (its GENCLS/GENROU sheets give them).
    D : float, list, or None
        Damping on the system base, pu power per pu speed. ``None``: the case's own
        (converted to the system base), with ``D_missing`` where the case has none or zero.
    D_missing : float, optional
        For machines whose case damping is zero or absent: :math:`D_i = 2 H_i` times this
        rate (1/s; a speed deviation then decays at this rate on a stiff network).
        Algorithm 1 needs asymptotic stability, which no damping at all does not give.
    frequency : float, optional
        Rated frequency (Hz); default the case's (ANDES: its machines' ``fn``).
    equilibrium : "powerflow" or list of m angles
        ``"powerflow"``: :math:`\\delta_0` = internal angles of the solved flow and
        :math:`P_m` = its dispatch; a list of angles: :math:`P_m := P_e(\\delta_0)`.
    stability : {"resync", "no_slip"}
        What counts as stable; it decides ``W`` and the early stop (see
        :class:`zubov_exp.systems.ne39.NE39`, whose notions these are for any ``m``).
    region_omega, region_delta : float or list of m, optional
        Half-widths of the region ``R`` around the equilibrium per machine: speed (rad/s,
        default 1.5) and angle (rad, default 0.4 pi), NE39's.
    name, source : str
        The system's name (data-set files, metrics folders) and where its data come from.

    The grid interface (what faults, post-fault systems, CCTs, fault-on sampling and the
    topology figure ask; nothing asks the class): ``network`` (:class:`GridNetwork`:
    buses, branches, machines' buses, voltages, loads), ``bus_ids``, ``gen_buses``, ``H``,
    ``D``, ``E``, ``Pm``, ``omega0``, :meth:`reduced_admittance` (pre-fault, fault-on,
    post-fault networks), :meth:`fault_on_params`, :meth:`with_stability` and
    :meth:`from_absolute`.
    """

    name = "grid"
    source = ""
    #: the grid interface is there (what the transient code checks instead of a class)
    is_grid = True
    #: steady frequency offset of the frame (rad/s); 0 for a grid at its own equilibrium
    freq_offset = 0.0
    #: whether describe() names the case (False keeps NE39's data-set keys as they were)
    _describe_case = True

    def __init__(self, network: str, machines: dict | None = None, D: Any = None,
                 D_missing: float | None = None, frequency: float | None = None,
                 equilibrium: Any = "powerflow", stability: str = "resync",
                 region_omega: Any = REGION_OMEGA, region_delta: Any = REGION_DELTA,
                 name: str = "grid", source: str = ""):
        self.name = str(name)
        if source:
            self.source = str(source)
        if not isinstance(stability, str) or stability not in STABILITY_CHOICES:
            raise ValueError(
                f"{self.name}: unknown stability notion {stability!r}; expected one of "
                f"{list(STABILITY_CHOICES)}"
            )
        self.stability = stability
        self.network_spec = network
        self.network = net = build_network(network, machines)
        m = len(net.gen_buses)
        self.D = self._damping(D, D_missing, net, m)
        if frequency is None:
            frequency = net.frequency if np.isfinite(net.frequency) else 60.0
        try:
            fn = float(frequency)
        except (TypeError, ValueError):
            fn = float("nan")
        if not (np.isfinite(fn) and fn > 0):
            raise ValueError(f"{self.name}: frequency must be a positive number of Hz, got "
                             f"{frequency!r}")
        self.frequency = fn
        self.omega0 = 2.0 * np.pi * fn
        Yr = kron_reduce(net)
        self.G, self.B = Yr.real.copy(), Yr.imag.copy()
        self.H = net.H.copy()
        self.xd = net.xd.copy()
        self.E = np.abs(net.E_complex)
        self.bus_ids = net.bus_ids.copy()
        self.gen_buses = net.gen_buses.copy()
        if isinstance(equilibrium, str):
            if equilibrium != "powerflow":
                raise ValueError(f"{self.name}: equilibrium must be 'powerflow' or a list of "
                                 f"{m} angles (rad), got {equilibrium!r}")
            self.equilibrium_choice = "powerflow"
            self.delta0 = np.angle(net.E_complex)
        else:
            try:
                d0 = np.asarray(equilibrium, dtype=np.float64).reshape(-1)
            except (TypeError, ValueError):
                d0 = np.zeros(0)
            if d0.size != m or not np.all(np.isfinite(d0)):
                raise ValueError(f"{self.name}: equilibrium must be 'powerflow' or a list of "
                                 f"{m} angles (rad), got {equilibrium!r}")
            self.equilibrium_choice = d0.tolist()
            self.delta0 = d0
        self.Pm = electrical_power(self.delta0, self.E, self.G, self.B)
        x0 = np.empty(2 * m)
        x0[0::2], x0[1::2] = self.omega0, self.delta0
        half = np.empty(2 * m)
        half[0::2] = per_machine(region_omega, m, "region_omega", self.name, positive=True)
        half[1::2] = per_machine(region_delta, m, "region_delta", self.name, positive=True)
        names = [f"{v}_{i}" for i in range(1, m + 1) for v in ("omega", "delta")]
        super().__init__(names, x0, Box(x0 - half, x0 + half))
        self.angle_indices = tuple(range(1, 2 * m, 2))
        self._params = {None: swing_params(self.E, self.Pm, self.H, self.D, self.G, self.B,
                                           self.omega0)}

    def _damping(self, D, D_missing, net: GridNetwork, m: int) -> np.ndarray:
        if D is not None:
            return per_machine(D, m, "D", self.name)
        case = np.array(net.D_case, dtype=np.float64)
        none = ~np.isfinite(case) | (case == 0)
        if none.any():
            if D_missing is None:
                raise ValueError(f"{self.name}: the case gives no damping for machine(s) "
                                 f"{(np.flatnonzero(none) + 1).tolist()}; set D or D_missing "
                                 f"(Algorithm 1 needs asymptotic stability)")
            rate = per_machine(D_missing, 1, "D_missing", self.name, positive=True)[0]
            case[none] = 2.0 * net.H[none] * rate
        return per_machine(case, m, "D", self.name)

    # ---- the grid interface
    @property
    def n_machines(self) -> int:
        return len(self.gen_buses)

    def reduced_admittance(self, faulted_bus: int | None = None,
                           tripped_branch: int | None = None) -> np.ndarray:
        """:func:`kron_reduce` of this grid's network (bus number, branch row)."""
        return kron_reduce(self.network, faulted_bus, tripped_branch)

    def fault_on_params(self, bus: int) -> dict:
        """Swing parameters with bus ``bus`` shorted to ground (E, Pm, H, D kept)."""
        Yf = self.reduced_admittance(int(bus))
        return swing_params(self.E, self.Pm, self.H, self.D, Yf.real, Yf.imag, self.omega0)

    def with_stability(self, stability: str) -> "SwingGrid":
        """A copy of this system in another stability notion (same numbers)."""
        if not isinstance(stability, str) or stability not in STABILITY_CHOICES:
            raise ValueError(f"{self.name}: unknown stability notion {stability!r}; expected "
                             f"one of {list(STABILITY_CHOICES)}")
        new = copy.copy(self)
        new.__dict__ = {k: v for k, v in self.__dict__.items()
                        if k not in ("_xe_cache", "_stab_cache")}
        new._params = {None: self._params[None]}
        new.stability = stability
        return new

    def from_absolute(self, x, t) -> np.ndarray:
        """States ``x`` (N, 2m) of the non-rotating frame at times ``t`` -> this system's
        frame (a copy; shifted by ``freq_offset`` where a post-fault system drifts)."""
        x = np.array(x, dtype=np.float64, copy=True)
        if self.freq_offset:
            t = np.asarray(t, dtype=np.float64)
            x[..., 0::2] -= self.freq_offset
            x[..., 1::2] -= self.freq_offset * t[..., None] if t.ndim else self.freq_offset * t
        return x

    def to_absolute(self, x, t) -> np.ndarray:
        """Inverse of :meth:`from_absolute`."""
        x = np.array(x, dtype=np.float64, copy=True)
        if self.freq_offset:
            t = np.asarray(t, dtype=np.float64)
            x[..., 0::2] += self.freq_offset
            x[..., 1::2] += self.freq_offset * t[..., None] if t.ndim else self.freq_offset * t
        return x

    # ---- the System contract
    def params_for(self, x) -> dict[str, Any]:
        """The swing parameters as arrays of ``x``'s kind (torch: cached per device, dtype)."""
        xp = xp_of(x)
        if xp is np:
            return self._params[None]
        key = (x.device, x.dtype)
        p = self._params.get(key)
        if p is None:
            p = {k: (xp.as_tensor(v, dtype=x.dtype, device=x.device)
                     if isinstance(v, np.ndarray) else v)
                 for k, v in self._params[None].items()}
            self._params[key] = p
        return p

    def f(self, x):
        """Swing equations, batched ``(N, 2m) -> (N, 2m)`` (numpy or torch)."""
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

    def numba_rhs(self):
        """Algorithm 1's compiled right-hand side
        (:func:`zubov_exp.systems.swing_numba.swing_hook`), built for 60 Hz (its rated speed is
        a compile-time constant); ``None`` (the torch path) for a grid of another frequency."""
        if self.omega0 != OMEGA0_KERNEL:
            return None
        from zubov_exp.systems.swing_numba import swing_hook

        return swing_hook(self)

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """Analytic Jacobian :math:`\\partial f / \\partial x` at one state, ``(2m, 2m)``.

        With :math:`d_{ij} = \\delta_i - \\delta_j`,
        :math:`\\partial P_{e,i}/\\partial \\delta_j = E_i E_j (G_{ij} \\sin d_{ij}
        - B_{ij} \\cos d_{ij})` for :math:`j \\ne i` and
        :math:`\\partial P_{e,i}/\\partial \\delta_i = -\\sum_{j \\ne i}` of the same terms.
        """
        x = np.asarray(x, dtype=np.float64).reshape(-1)
        if x.size != self.dim:
            raise ValueError(f"{self.name}.jacobian: x must have {self.dim} entries, got {x.size}")
        d = x[1::2]
        dij = d[:, None] - d[None, :]
        EE = self.E[:, None] * self.E[None, :]
        dP = EE * (self.G * np.sin(dij) - self.B * np.cos(dij))
        np.fill_diagonal(dP, 0.0)
        dP[np.diag_indices(len(d))] = -dP.sum(axis=1)
        c = self.omega0 / (2.0 * self.H)
        J = np.zeros((self.dim, self.dim))
        iw, idl = np.arange(0, self.dim, 2), np.arange(1, self.dim, 2)
        J[np.ix_(iw, idl)] = -c[:, None] * dP
        J[iw, iw] = -c * self.D / self.omega0
        J[idl, iw] = 1.0
        return J

    def describe(self) -> dict:
        out = super().describe()
        out.update(D=key_floats(self.D), equilibrium_choice=self.equilibrium_choice,
                   H=key_floats(self.H), Pm=key_floats(self.Pm), E=key_floats(self.E))
        if self._describe_case:
            out.update(network=self.network_spec, frequency=self.frequency)
        if self.stability != "resync":  # the default keeps every existing data-set key
            out["stability"] = self.stability
        return out


def require_grid(system, what: str = "transient stability") -> None:
    """Raise ``ValueError`` unless ``system`` offers the grid interface (:class:`SwingGrid`)."""
    if not getattr(system, "is_grid", False):
        raise ValueError(f"{what} needs a power grid: it needs an NE39 system, got "
                         f"{type(system).__name__}, or another SwingGrid (a grid from a case "
                         f"file, conf/system/<grid>.yaml)")


# ------------------------------------------------------------------------------ the faults

def find_branch(system, line) -> int:
    """Row of the branch joining the two buses ``line = (a, b)`` (either order; bus numbers
    of the case file)."""
    try:
        a, b = (int(v) for v in line)
        ok = all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in line)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{system.name} fault: a branch is a pair of bus numbers such as "
                         f"(16, 17), got {line!r}")
    pairs = [tuple(p) for p in np.asarray(system.network.branches).tolist()]
    for i, (f, t) in enumerate(pairs):
        if {f, t} == {a, b} and a != b:
            return i
    raise ValueError(f"{system.name} fault: no branch joins buses {a} and {b} in its case "
                     f"(its {len(pairs)} branches, e.g. {pairs[:3]}...), got {line!r}")


def check_no_island(system, index: int) -> None:
    """Raise ``ValueError`` if removing branch ``index`` splits the buses into islands."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    net = system.network
    rows = net.bus_rows
    br = np.delete(np.asarray(net.branches), int(index), axis=0)
    br = np.array([[rows[int(f)], rows[int(t)]] for f, t in br], dtype=np.int64).reshape(-1, 2)
    n = len(net.bus_ids)
    graph = coo_matrix((np.ones(len(br)), (br[:, 0], br[:, 1])), shape=(n, n))
    count, labels = connected_components(graph, directed=False)
    if count > 1:
        f, t = net.branches[int(index)]
        small = np.bincount(labels).argmin()
        cut = [int(b) for b in net.bus_ids[labels == small]]
        raise ValueError(f"{system.name} fault: tripping branch {int(f)}-{int(t)} islands the "
                         f"network (buses {cut} lose their connection to the rest); pick "
                         f"another branch")


def check_bus(system, bus) -> int:
    """``bus`` as an int if it is a bus number of the case, else a one-line ``ValueError``."""
    buses = [int(b) for b in system.bus_ids]
    if isinstance(bus, bool) or not isinstance(bus, numbers.Integral) or int(bus) not in buses:
        shown = (f"{buses[0]}..{buses[-1]}" if buses == list(range(buses[0], buses[-1] + 1))
                 else f"{sorted(buses)[:5]}... ({len(buses)} buses)")
        raise ValueError(
            f"{system.name} fault: bus must be one of the case's bus numbers {shown} "
            f"(internal generator nodes cannot be faulted), got {bus!r}"
        )
    return int(bus)


def fault_networks(system, bus, tripped_line=None) -> tuple[int, int | None]:
    """Check a fault case and return ``(bus, branch row or None)``.

    ``tripped_line`` (two bus numbers) is the branch the protection opens at clearing; it
    must exist, touch the faulted bus and leave the network in one piece.
    """
    require_grid(system)
    bus = check_bus(system, bus)
    if tripped_line is None:
        return bus, None
    index = find_branch(system, tripped_line)
    f, t = (int(v) for v in system.network.branches[index])
    if bus not in (f, t):
        raise ValueError(f"{system.name} fault: the tripped branch {f}-{t} does not touch the "
                         f"faulted bus {bus}; the protection opens a branch at the fault")
    check_no_island(system, index)
    return bus, index


def fault_on_trajectory(system, bus: int, t_end: float, *, x0=None, rtol: float = 1e-10,
                        atol: float = 1e-10):
    """The fault-on trajectory of a bolted fault at ``bus`` on ``[0, t_end]``, from
    ``system.equilibrium`` or ``x0``, as a callable ``t (T,) -> x (T, 2m)`` (scipy DOP853
    dense output)."""
    from scipy.integrate import solve_ivp

    p = system.fault_on_params(bus)
    start = system.equilibrium if x0 is None else np.asarray(x0, dtype=np.float64)
    sol = solve_ivp(lambda _t, y: swing_rhs(y, p), (0.0, float(t_end)), start, method="DOP853",
                    rtol=rtol, atol=atol, dense_output=True)
    if not sol.success:  # pragma: no cover
        raise RuntimeError(f"{system.name} fault at bus {bus}: fault-on integration failed: "
                           f"{sol.message}")
    return lambda t: sol.sol(np.atleast_1d(np.asarray(t, dtype=np.float64))).T


def simulate_fault(system, bus: int, t_clear: float, *, rtol: float = 1e-10,
                   atol: float = 1e-10) -> np.ndarray:
    """Post-fault state after a three-phase fault at ``bus`` cleared after ``t_clear`` s.

    Integrates the fault-on system (bus ``bus`` deleted before the Kron reduction) from
    ``system.equilibrium`` over :math:`[0, t_{clear}]` with scipy's DOP853; ``t_clear = 0``
    returns the equilibrium. ``bus`` is a bus number of the case; the result is the
    ``2m``-state at clearing, ordered ``[omega_1, delta_1, ..., omega_m, delta_m]``.
    """
    from scipy.integrate import solve_ivp

    if not getattr(system, "is_grid", False):
        raise TypeError(f"simulate_fault needs a power grid (an NE39 system or another "
                        f"SwingGrid), got {type(system).__name__}")
    bus = check_bus(system, bus)
    try:
        t_clear = float(t_clear)
    except (TypeError, ValueError):
        raise ValueError(f"{system.name} fault: t_clear must be a number of seconds, got "
                         f"{t_clear!r}") from None
    if not np.isfinite(t_clear) or t_clear < 0:
        raise ValueError(f"{system.name} fault: t_clear must be finite and >= 0 s, got "
                         f"{t_clear!r}")
    x0 = system.equilibrium.copy()
    if t_clear == 0.0:
        return x0
    p = system.fault_on_params(bus)
    sol = solve_ivp(lambda _t, y: swing_rhs(y, p), (0.0, t_clear), x0, method="DOP853",
                    rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover
        raise RuntimeError(f"{system.name} fault at bus {bus}: integration failed: {sol.message}")
    return sol.y[:, -1].copy()
