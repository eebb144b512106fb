"""What Algorithm 1 returns, and the parameters it takes (shared by every solver)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from zubov_exp.analysis import alpha_for
from zubov_exp.checks import require_positive


class Status(IntEnum):
    """Why the integration of one sample stopped."""

    CONVERGED = 0  #: dz/dt < delta_I at a chunk end: V = tanh(alpha z)
    EXCEEDED_M = 1  #: z > M: V = 1
    DIVERGED = 2  #: state non-finite or beyond x_max: V = 1
    TIME_CAP = 3  #: t reached t_max before either rule: V = 1 (never called stable)
    STEP_FAILED = 4  #: step size underflow / solver failure: V = 1
    POLE_SLIP = 5  #: the system's unstable event fired (NE39 no_slip: a pole slip): V = 1



def status_counts(status: np.ndarray) -> dict:
    """``{"n_converged": ..., "n_exceeded_m": ..., ...}``: how many samples stopped for each
    :class:`Status` (all of them, zeros included)."""
    return {f"n_{s.name.lower()}": int((status == s).sum()) for s in Status}

@dataclass(frozen=True)
class ZubovParams:
    """Parameters of Algorithm 1.

    ``M`` ends a trajectory as unstable once ``z > M``; ``delta_I`` ends it as converged once
    ``dz/dt = W(x) < delta_I`` at the end of a chunk of length ``dT``; ``alpha`` scales
    ``V = tanh(alpha z)`` (``None``: ``20 / M``, the paper's rule). ``t_max`` caps the time
    (a capped sample gets V = 1), ``x_max`` is the divergence guard on ``|x - x_e|_inf``.
    """

    M: float
    alpha: float | None = None
    delta_I: float = 1e-6
    dT: float = 1.0
    t_max: float = 1e4
    x_max: float = 1e6

    def __post_init__(self) -> None:
        for name in ("M", "delta_I", "dT", "t_max", "x_max"):
            require_positive(name, getattr(self, name))
        if self.alpha is not None:
            require_positive("alpha", self.alpha, note=" (or None for 20/M)")
        if self.t_max < self.dT:
            raise ValueError(f"t_max={self.t_max} must be at least one chunk dT={self.dT}")

    @property
    def alpha_value(self) -> float:
        return alpha_for(self.M, self.alpha)


@dataclass
class ZubovResult:
    """Algorithm 1 on N samples; every array has length N (trajectory arrays lead with N).

    ``V`` is ``tanh(alpha I)`` where converged and 1 elsewhere; ``I`` is ``z`` at the stop
    where converged and ``inf`` elsewhere; ``z`` is the value reached in every case.
    With ``t_eval``, ``x_eval`` (N, T, dim) and ``z_eval`` (N, T) hold the trajectory at those
    times, NaN after the sample stopped.
    """

    V: np.ndarray
    I: np.ndarray  # noqa: E741 - the paper's name
    converged: np.ndarray
    status: np.ndarray
    z: np.ndarray
    t_final: np.ndarray
    n_steps: np.ndarray
    params: ZubovParams
    solver: str
    wall_time: float = 0.0
    t_eval: np.ndarray | None = None
    x_eval: np.ndarray | None = None
    z_eval: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.V.size)

    @staticmethod
    def from_arrays(z, status, t_final, n_steps, params: ZubovParams, solver: str, **kw) -> "ZubovResult":
        z = np.asarray(z, dtype=np.float64)
        status = np.asarray(status, dtype=np.int8)
        conv = status == Status.CONVERGED
        I = np.where(conv, z, np.inf)  # noqa: E741
        V = np.where(conv, np.tanh(params.alpha_value * np.where(conv, z, 0.0)), 1.0)
        return ZubovResult(V=V, I=I, converged=conv, status=status, z=z,
                           t_final=np.asarray(t_final, dtype=np.float64),
                           n_steps=np.asarray(n_steps, dtype=np.int64),
                           params=params, solver=solver, **kw)

    @property
    def status_names(self) -> np.ndarray:
        """``status`` as names (``"CONVERGED"``, ``"EXCEEDED_M"``, ...); ``status`` stays int8."""
        return np.array([Status(int(s)).name for s in self.status], dtype=object)

    def summary(self) -> dict:
        """Counts per stopping reason, the stable fraction and the time per point."""
        n = len(self)
        out = {"n": n, "solver": self.solver, **status_counts(self.status)}
        out["stable_fraction"] = float(self.converged.mean()) if n else float("nan")
        out["wall_time_s"] = float(self.wall_time)
        out["seconds_per_point"] = float(self.wall_time / n) if n else float("nan")
        out["mean_steps"] = float(self.n_steps.mean()) if n else float("nan")
        if self.converged.any():
            out["max_I_converged"] = float(self.I[self.converged].max())
            out["max_t_converged"] = float(self.t_final[self.converged].max())
        return out

    @staticmethod
    def concatenate(parts: list["ZubovResult"]) -> "ZubovResult":
        first = parts[0]
        cat = lambda name: np.concatenate([getattr(p, name) for p in parts])  # noqa: E731
        traj = first.t_eval is not None
        return ZubovResult(
            V=cat("V"), I=cat("I"), converged=cat("converged"), status=cat("status"), z=cat("z"),
            t_final=cat("t_final"), n_steps=cat("n_steps"), params=first.params, solver=first.solver,
            wall_time=sum(p.wall_time for p in parts), t_eval=first.t_eval,
            x_eval=cat("x_eval") if traj else None, z_eval=cat("z_eval") if traj else None,
        )
