"""A fault case: the system, the faulted bus, the branch tripped at clearing (if any).

The system sits at its equilibrium; at ``t = 0`` bus ``k`` is shorted (a bolted three-phase
fault: the bus is deleted before the Kron reduction); at ``t_c`` the fault is cleared and
the post-fault network is the pre-fault one or the pre-fault one minus the tripped branch.
``E`` and ``Pm`` stay fixed, loads are constant admittances, ``D`` is the system's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zubov_exp.systems.ne39 import NE39, swing_rhs
from zubov_exp.systems.ne39_fault import fault_networks, fault_on_params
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
        (DOP853 dense output, absolute frame)."""
        from scipy.integrate import solve_ivp

        p = fault_on_params(self.system, self.bus)
        sol = solve_ivp(lambda _t, y: swing_rhs(y, p), (0.0, float(t_end)),
                        self.system.equilibrium, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True)
        if not sol.success:  # pragma: no cover
            raise RuntimeError(f"{self.label}: fault-on integration failed: {sol.message}")
        return lambda t: sol.sol(np.atleast_1d(np.asarray(t, dtype=np.float64))).T

    @staticmethod
    def cleared(post: NE39, x, t_clear) -> np.ndarray:
        """Absolute states at clearing (times ``t_clear``) in ``post``'s coordinates."""
        if isinstance(post, PostFaultNE39):
            return post.from_absolute(x, t_clear)
        return np.array(x, dtype=np.float64)


def fault_case(system: NE39, fault_bus, tripped_line=None) -> FaultCase:
    """Check a case (one-line ``ValueError`` for an unknown bus, a missing branch, one that
    does not touch the bus or one whose loss islands the network) and build it."""
    if not isinstance(system, NE39):
        raise ValueError(f"transient stability needs an NE39 system, got {type(system).__name__}")
    bus, branch = fault_networks(system, fault_bus, tripped_line)
    line = None if branch is None else tuple(int(v) for v in system.network.branches[branch])
    return FaultCase(system, bus, branch, line)
