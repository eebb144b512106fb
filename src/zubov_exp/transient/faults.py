"""A fault case: the system, the faulted bus, the branch tripped at clearing (if any).

The system sits at its equilibrium; at ``t = 0`` bus ``k`` is shorted (a bolted three-phase
fault: the bus is deleted before the Kron reduction); at ``t_c`` the fault is cleared and
the post-fault network is the pre-fault one or the pre-fault one minus the tripped branch.
``E`` and ``Pm`` stay fixed, loads are constant admittances, ``D`` is the system's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zubov_exp.systems.grid import OMEGA0_KERNEL, SwingGrid, coi_relative, fault_networks, fault_on_trajectory
from zubov_exp.transient.postfault import post_fault_system


@dataclass(frozen=True)
class FaultCase:
    """A checked fault case (:func:`fault_case` builds it)."""

    system: SwingGrid
    bus: int
    branch: int | None
    tripped_line: tuple[int, int] | None
    _post: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def label(self) -> str:
        trip = "" if self.tripped_line is None else f", trip {self.tripped_line[0]}-{self.tripped_line[1]}"
        return f"fault at bus {self.bus}{trip}"

    def post(self, stability: str | None = None) -> SwingGrid:
        """The post-fault system (cached per stability notion)."""
        if stability not in self._post:
            line = None if self.tripped_line is None else self.tripped_line
            self._post[stability] = post_fault_system(self.system, line, stability=stability)
        return self._post[stability]

    def fault_on(self, t_end: float, *, rtol: float = 1e-10, atol: float = 1e-10):
        """The fault-on trajectory on ``[0, t_end]`` as a callable ``t (T,) -> x (T, 2m)``
        (DOP853 dense output, absolute frame;
        :func:`~zubov_exp.systems.grid.fault_on_trajectory`)."""
        return fault_on_trajectory(self.system, self.bus, t_end, rtol=rtol, atol=atol)

    @staticmethod
    def cleared(post: SwingGrid, x, t_clear) -> np.ndarray:
        """Absolute states at clearing (times ``t_clear``) in ``post``'s coordinates
        (:meth:`~zubov_exp.systems.grid.SwingGrid.from_absolute`: a copy, shifted into the
        rotating frame of a post-fault system that drifts)."""
        return post.from_absolute(x, t_clear)


class FaultOnMarch:
    """Fault-on trajectories of several cases of one system, each integrated only as far as
    asked (:meth:`advance`), and read back at any time already covered (:meth:`states`).

    A CCT search by ``V_NN`` needs ``x_f(t)`` up to a little past the CCT only, and each
    further second of a fault-on run, after the machines have lost step, costs most (the
    angles race). The cases advanced together are one compiled call
    (:func:`~zubov_exp.transient.swing_kernel.dopri5_many`: Dormand--Prince 5(4), steps of
    at most ``h_max``), each case on its own fault-on network with its own steps, continued
    from where it stopped; read-back is the pair's dense output between accepted steps.
    Tests: against scipy's DOP853 at 1e-10 (tests/test_fault_on.py).
    """

    def __init__(self, cases: list[FaultCase], *, rtol: float = 1e-6, atol: float = 1e-6,
                 h_max: float = 0.1):
        if len({id(c.system) for c in cases}) > 1:
            raise ValueError("FaultOnMarch: the cases must share one system")
        if not (np.isfinite(h_max) and h_max > 0):
            raise ValueError(f"FaultOnMarch: h_max must be a positive number of seconds, "
                             f"got {h_max!r}")
        from zubov_exp.solvers.rk import StepController
        from zubov_exp.solvers.tableau import get_tableau

        self.cases, self.rtol, self.atol = list(cases), float(rtol), float(atol)
        self.h_max = float(h_max)
        tab, ctl = get_tableau("dopri5"), StepController()
        self._tab = (np.ascontiguousarray(tab.a), tab.b.copy(), tab.e.copy(), tab.dense.copy(),
                     ctl.safety, ctl.factor_min, ctl.factor_max)
        w0 = {float(c.system.omega0) for c in self.cases}
        if w0 - {OMEGA0_KERNEL}:
            raise ValueError(f"FaultOnMarch: the compiled fault-on kernel "
                             f"(transient/swing_kernel.py) runs at 60 Hz (omega0 = 120 pi), got "
                             f"a grid at {sorted(w0)[0] / (2 * np.pi):g} Hz")
        ps = [c.system.fault_on_params(c.bus) for c in self.cases]
        # the machines' constants are the system's (shared); each case has its network's K
        self._shared = tuple(np.ascontiguousarray(ps[0][k]) for k in ("E", "Pm", "c", "Dn")
                             ) if ps else ()
        self._K = np.ascontiguousarray([p["K"] for p in ps])
        # for the pole-slip stop: centre-of-angle weights and the equilibrium's COI angles
        system = self.cases[0].system if self.cases else None
        H = np.asarray(system.H if system is not None else [], dtype=np.float64)
        self._w_coi = H / H.sum() if H.size else H
        self._ref = (np.ascontiguousarray(coi_relative(
            np.asarray(system.equilibrium, dtype=np.float64)[1::2], H)) if H.size else H)
        self.frontier = np.zeros(len(self.cases))
        self._knots: list[list] = [[] for _ in self.cases]  # per case: [(ts, ys, fs, rs)] chunks
        self._store = None  # the knots of all cases stacked for read-back (states_flat)
        self._h = np.full(len(self.cases), 1e-3)  # next trial step per case
        self.n_runs, self.seconds = 0, 0.0  # advance calls that integrated, and their wall time
        self.n_steps = 0  # accepted steps, all cases

    def advance(self, ids, t_end: float, *, slip: float | None = None) -> None:
        """Integrate each case of ``ids`` on to ``t_end`` (a case already there stays).

        ``slip`` (rad): stop a case early, at the first step after which a machine's angle
        from the centre of angle lies more than ``slip`` from its value at the system's
        equilibrium (the fault-on trajectory has slipped a pole); its frontier is then that
        step's time, below ``t_end``.
        """
        import time

        from zubov_exp.transient.swing_kernel import dopri5_many

        start = time.perf_counter()
        t_end = float(t_end)
        ids = np.array([int(i) for i in ids if self.frontier[int(i)] < t_end], dtype=np.int64)
        if ids.size:
            self.n_runs += 1
            self._store = None
        slip = np.inf if slip is None else float(slip)
        while ids.size:
            y0 = np.array([self._knots[i][-1][1][-1] if self._knots[i]
                           else self.cases[i].system.equilibrium for i in ids], dtype=np.float64)
            TS, YS, FS, RS, N, H, SL = dopri5_many(
                y0, self.frontier[ids], t_end, self._h[ids], *self._shared, self._K[ids],
                self.rtol, self.atol, self.h_max, *self._tab, 256, self._w_coi, self._ref, slip)
            for row, i in enumerate(ids):
                n, knots = int(N[row]), self._knots[i]
                first = 1 if knots else 0  # a later chunk repeats its start
                if knots:  # the previous chunk's last row gets this chunk's first step
                    knots[-1][3][-1] = RS[row, 0]
                knots.append((TS[row, first:n + 1], YS[row, first:n + 1], FS[row, first:n + 1],
                              RS[row, first:n + 1]))
                self.frontier[i], self._h[i] = TS[row, n], H[row]
                self.n_steps += n
            # those that ran out of room (not those that slipped): on from there
            ids = ids[(self.frontier[ids] < t_end) & ~SL]
        self.seconds += time.perf_counter() - start

    def states(self, i: int, t) -> np.ndarray:
        """``x_f(t)`` of case ``i`` at the times ``t`` (all at most its frontier), ``(T, 2m)``."""
        return self.states_many([(i, t)])[0]

    def states_many(self, points) -> list[np.ndarray]:
        """:meth:`states` of each ``(case, times)`` of ``points``."""
        lens = [np.size(t) for _, t in points]
        flat = self.states_flat(points)
        edges = np.cumsum([0] + lens).tolist()
        return [flat[u:v] for u, v in zip(edges[:-1], edges[1:])]

    def states_flat(self, points) -> np.ndarray:
        """:meth:`states_many` stacked into one ``(sum of T, 20)`` array, in one compiled
        call for all cases."""
        from zubov_exp.transient.swing_kernel import dense_eval

        if self._store is None:  # every case's knots in one set of arrays (until advanced)
            parts, starts, stops, n = [], [], [], 0
            for i, knots in enumerate(self._knots):
                if knots:
                    joined = knots[0] if len(knots) == 1 else tuple(
                        np.concatenate(a) for a in zip(*knots))
                else:  # nothing marched: the equilibrium at t = 0
                    y = np.asarray(self.cases[i].system.equilibrium, dtype=np.float64)[None]
                    joined = (np.zeros(1), y, np.zeros_like(y), np.zeros_like(y))
                parts.append(joined)
                starts.append(n)
                n += joined[0].size
                stops.append(n)
            arrays = (tuple(np.concatenate(a) for a in zip(*parts)) if parts
                      else (np.zeros(0), *np.zeros((3, 0, 0))))
            self._store = (*arrays, np.array(starts, dtype=np.int64),
                           np.array(stops, dtype=np.int64))
        times = [np.atleast_1d(np.asarray(t, dtype=np.float64)) for _, t in points]
        t = np.concatenate(times) if times else np.zeros(0)
        case = np.repeat(np.array([int(i) for i, _ in points], dtype=np.int64),
                         [tt.size for tt in times])
        if t.size:
            bad = (t < 0) | (t > self.frontier[case])
            if bad.any():
                r = int(np.argmax(bad))
                i = int(case[r])
                tt = t[case == i]
                raise ValueError(f"FaultOnMarch.states: times {tt.min():g}..{tt.max():g} s "
                                 f"outside [0, {self.frontier[i]:g}] s covered so far")
        dim = self.cases[0].system.dim if self.cases else 0
        out = np.empty((t.size, dim))
        dense_eval(*self._store, case, t, out)
        return out


def fault_case(system: SwingGrid, fault_bus, tripped_line=None) -> FaultCase:
    """Check a case (one-line ``ValueError`` for a system that is no grid, an unknown bus, a
    missing branch, one that does not touch the bus or one whose loss islands the network)
    and build it. Bus numbers are those of the case file."""
    bus, branch = fault_networks(system, fault_bus, tripped_line)
    line = None if branch is None else tuple(int(v) for v in system.network.branches[branch])
    return FaultCase(system, bus, branch, line)
