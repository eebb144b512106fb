"""A fault case: the system, the faulted bus, the branch tripped at clearing (if any).

The system sits at its equilibrium; at ``t = 0`` bus ``k`` is shorted (a bolted three-phase
fault: the bus is deleted before the Kron reduction); at ``t_c`` the fault is cleared and
the post-fault network is the pre-fault one or the pre-fault one minus the tripped branch.
``E`` and ``Pm`` stay fixed, loads are constant admittances, ``D`` is the system's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zubov_exp.systems.ne39 import NE39, reduced_admittance, swing_params, swing_rhs
from zubov_exp.systems.ne39_fault import fault_networks, fault_on_trajectory
from zubov_exp.transient.postfault import PostFaultNE39, post_fault_system


@dataclass(frozen=True)
class FaultCase:
    """A checked fault case (:func:`fault_case` builds it)."""

    system: NE39
    bus: int
    branch: int | None
    tripped_line: tuple[int, int] | None
    _post: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def label(self) -> str:
        trip = "" if self.tripped_line is None else f", trip {self.tripped_line[0]}-{self.tripped_line[1]}"
        return f"fault at bus {self.bus}{trip}"

    def post(self, stability: str | None = None) -> NE39:
        """The post-fault system (cached per stability notion)."""
        if stability not in self._post:
            line = None if self.tripped_line is None else self.tripped_line
            self._post[stability] = post_fault_system(self.system, line, stability=stability)
        return self._post[stability]

    def fault_on(self, t_end: float, *, rtol: float = 1e-10, atol: float = 1e-10):
        """The fault-on trajectory on ``[0, t_end]`` as a callable ``t (T,) -> x (T, 20)``
        (DOP853 dense output, absolute frame;
        :func:`~zubov_exp.systems.ne39_fault.fault_on_trajectory`)."""
        return fault_on_trajectory(self.system, self.bus, t_end, rtol=rtol, atol=atol)

    @staticmethod
    def cleared(post: NE39, x, t_clear) -> np.ndarray:
        """Absolute states at clearing (times ``t_clear``) in ``post``'s coordinates."""
        if isinstance(post, PostFaultNE39):
            return post.from_absolute(x, t_clear)
        return np.array(x, dtype=np.float64)


def stacked_fault_on_rhs(cases: list[FaultCase]):
    """``(t, y) -> y'`` of the fault-on systems of ``cases`` side by side: ``y`` holds the
    ``len(cases)`` 20-states one after another. :func:`~zubov_exp.systems.ne39.swing_rhs`
    itself, on one system of all their machines whose network is the fault-on networks'
    block-diagonal union (the cases share ``E``, ``Pm``, ``H`` and ``D``: those of one
    system): one matrix product per call instead of one per case."""
    from scipy.linalg import block_diag

    system, n = cases[0].system, len(cases)
    Ys = [reduced_admittance(c.bus) for c in cases]
    p = swing_params(np.tile(system.E, n), np.tile(system.Pm, n), np.tile(system.H, n),
                     np.tile(system.D, n), block_diag(*[Y.real for Y in Ys]),
                     block_diag(*[Y.imag for Y in Ys]))

    def rhs(_t, y):
        return swing_rhs(y, p)

    return rhs


class FaultOnMarch:
    """Fault-on trajectories of several cases of one system, integrated together only as
    far as asked (:meth:`advance`), and read back at any time already covered
    (:meth:`states`).

    A CCT search by ``V_NN`` needs ``x_f(t)`` up to a little past the CCT only, and each
    further second of a fault-on run, after the machines have lost step, costs most (the
    angles race). The cases still marching are one stacked scipy DOP853 run per
    :meth:`advance` call (one Python step loop for all of them: the cost of a step is
    mostly call overhead, so ten cases cost little more than one); a case that is no longer
    advanced drops out of the stack.
    """

    def __init__(self, cases: list[FaultCase], *, rtol: float = 1e-6, atol: float = 1e-6):
        if len({id(c.system) for c in cases}) > 1:
            raise ValueError("FaultOnMarch: the cases must share one system")
        self.cases, self.rtol, self.atol = list(cases), float(rtol), float(atol)
        self.frontier = np.zeros(len(cases))
        self._segments: list[list] = [[] for _ in cases]  # per case: (t0, t1, sol, column)
        self.n_runs, self.seconds = 0, 0.0  # stacked runs so far, and their wall time

    def advance(self, ids, t_end: float) -> None:
        """Integrate the cases ``ids`` (all at the same frontier) on to ``t_end``."""
        import time

        from scipy.integrate import solve_ivp

        start = time.perf_counter()
        ids = [int(i) for i in ids]
        t0 = float(self.frontier[ids[0]])
        if any(self.frontier[i] != t0 for i in ids):
            raise ValueError("FaultOnMarch.advance: the cases are at different times")
        if t_end <= t0:
            return
        y0 = np.concatenate(self.states_many([(i, [t0]) for i in ids])).ravel()
        sol = solve_ivp(stacked_fault_on_rhs([self.cases[i] for i in ids]), (t0, float(t_end)),
                        y0, method="DOP853", rtol=self.rtol, atol=self.atol, dense_output=True)
        if not sol.success:  # pragma: no cover
            raise RuntimeError(f"fault-on integration failed: {sol.message}")
        self.n_runs += 1
        for col, i in enumerate(ids):
            self._segments[i].append((t0, float(t_end), sol.sol, col))
            self.frontier[i] = float(t_end)
        self.seconds += time.perf_counter() - start

    def states(self, i: int, t) -> np.ndarray:
        """``x_f(t)`` of case ``i`` at the times ``t`` (all at most its frontier), ``(T, 20)``."""
        return self.states_many([(i, t)])[0]

    def states_many(self, points) -> list[np.ndarray]:
        """:meth:`states` of each ``(case, times)`` of ``points``; each stacked run's dense
        output is evaluated once, at all the times asked of its cases."""
        d = self.cases[0].system.dim
        outs, asks = [], {}  # asks: id(run) -> (run, [(out, rows, column, times)])
        for i, t in points:
            t = np.atleast_1d(np.asarray(t, dtype=np.float64))
            if t.size and (t.min() < 0 or t.max() > self.frontier[i]):
                raise ValueError(f"FaultOnMarch.states: times {t.min():g}..{t.max():g} s "
                                 f"outside [0, {self.frontier[i]:g}] s covered so far")
            out = np.tile(self.cases[i].system.equilibrium, (t.size, 1))  # t = 0: no run yet
            for t0, t1, sol, col in self._segments[i]:
                rows = np.flatnonzero((t > t0) & (t <= t1))
                if rows.size:
                    asks.setdefault(id(sol), (sol, []))[1].append((out, rows, col, t[rows]))
            outs.append(out)
        for sol, items in asks.values():
            y = sol(np.concatenate([tt for *_, tt in items]))
            start = 0
            for out, rows, col, tt in items:
                out[rows] = y[col * d:(col + 1) * d, start:start + tt.size].T
                start += tt.size
        return outs


def fault_case(system: NE39, fault_bus, tripped_line=None) -> FaultCase:
    """Check a case (one-line ``ValueError`` for an unknown bus, a missing branch, one that
    does not touch the bus or one whose loss islands the network) and build it."""
    if not isinstance(system, NE39):
        raise ValueError(f"transient stability needs an NE39 system, got {type(system).__name__}")
    bus, branch = fault_networks(system, fault_bus, tripped_line)
    line = None if branch is None else tuple(int(v) for v in system.network.branches[branch])
    return FaultCase(system, bus, branch, line)
