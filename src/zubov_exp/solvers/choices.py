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
    # the default: "compiled" where the system has a numba right-hand side and the run is on
    # the CPU (with or without t_eval), else "batched" (zubov_exp.solvers.zubov_values)
    "auto": SolverChoice(method="dop853", rtol=1e-8, atol=1e-10),
    # compiled per-sample kernel (numba), the torch path's error control; DOP853 8(5,3):
    # fewer right-hand sides than dopri5 at these tolerances (benchmarks/README.md, issue 25)
    "compiled": SolverChoice(method="dop853", rtol=1e-8, atol=1e-10),
    # ours: all samples at once in torch float64, Dormand-Prince 5(4) (or "tsit5")
    "batched": SolverChoice(method="dopri5", rtol=1e-8, atol=1e-10),
    # the reference: scipy solve_ivp per sample
    "scipy": SolverChoice(method="DOP853", rtol=1e-12, atol=1e-12),
}
