"""The solvers of Algorithm 1 by name, with their default method and tolerances: the one list
that :func:`~zubov_exp.solvers.zubov_values`, the typed config (``solver.name``) and
``conf/solver/*.yaml`` (through the ``solver_default`` resolver) read."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SolverChoice:
    """Defaults of one solver (used where ``method``, ``rtol`` or ``atol`` is None)."""

    method: str
    rtol: float
    atol: float


SOLVERS: dict[str, SolverChoice] = {
    # ours: all samples at once in torch float64, Dormand-Prince 5(4) (or "tsit5")
    "batched": SolverChoice(method="dopri5", rtol=1e-8, atol=1e-10),
    # the reference: scipy solve_ivp per sample
    "scipy": SolverChoice(method="DOP853", rtol=1e-12, atol=1e-12),
}
