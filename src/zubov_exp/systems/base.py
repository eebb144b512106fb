"""The :class:`System` interface: an autonomous ODE ``x' = f(x)`` and Zubov's weight ``W``.

A system knows nothing about solvers, networks or files. Every method is batched: it takes
an array of shape ``(N, dim)`` (numpy or torch, float64) and returns ``(N, dim)`` for
:meth:`System.f` and ``(N,)`` for :meth:`System.W`. Implementations use only operations that
exist with the same name in numpy and torch (through the ``xp`` namespace helper below), so
the same code serves the scipy reference, the batched torch solver and a GPU.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np


def xp_of(x: Any):
    """Return the array namespace (``numpy`` or ``torch``) that ``x`` belongs to."""
    if isinstance(x, np.ndarray):
        return np
    try:
        import torch

        if isinstance(x, torch.Tensor):
            return torch
    except ImportError:  # pragma: no cover - torch is a hard dependency
        pass
    return np


@dataclass(frozen=True)
class NumbaRhs:
    """A system's right-hand side for the compiled Algorithm 1 kernel (:meth:`System.numba_rhs`).

    ``fn(y, params, out, work)`` is a numba ``njit`` function (``cache=True``) over **one**
    sample: it reads the state from ``y[:dim]`` (``y`` may be longer: the kernel passes the
    augmented state ``(x, z)``) and writes ``f(x)`` into ``out[:dim]`` and ``W(x)`` into
    ``out[dim]`` -- the per-sample form of :meth:`System.f_and_W`. ``params`` is a tuple of
    numpy arrays and numbers the function reads (passed at run time, so one compiled
    function serves every parameter set of the same types); ``work`` is a float64 scratch
    array of ``work`` entries owned by the calling thread (never allocate inside ``fn``: an
    allocation costs as much as a small right-hand side). ``event(y, params) -> bool`` is
    the per-sample form of :meth:`System.unstable_event` (``None`` where the system has
    none). Both must give the batched methods' values to round-off; the kernel's cache key
    is their code (and that of the njit functions they call), so editing them recompiles.
    """

    fn: Any
    params: tuple
    event: Any = None
    work: int = 0


#: significant digits of the computed floats in :meth:`System.describe`
KEY_DIGITS = 9


def key_floats(values) -> list | float:
    """``values`` (a number or an array) rounded to :data:`KEY_DIGITS` significant digits,
    as JSON-ready Python floats, for :meth:`System.describe`.

    Why: a grid's ``Pm`` and the post-fault equilibria come from linear algebra whose last
    digits depend on the BLAS kernel the CPU gets (NE39's ``Pm``: 2.499999999999847 here,
    2.4999999999998477 with ``OPENBLAS_CORETYPE=Sandybridge``, 2.49999999999985 with
    ``Prescott``: ~1e-15 relative), and even on OpenBLAS's thread count. Hashed bit for bit,
    they gave every NE39 data set another name on another CPU. At 9 digits the rounding
    boundary lies ~1e6 such differences away; exact inputs (0.0, -3.0, 0.1) keep their JSON
    form, so keys of systems without computed floats are unchanged."""
    arr = np.asarray(values, dtype=np.float64)
    out = [float(f"{v:.{KEY_DIGITS}g}") for v in arr.reshape(-1)]
    return out[0] if arr.ndim == 0 else np.reshape(out, arr.shape).tolist()


@dataclass(frozen=True)
class Box:
    """An axis-aligned box ``{x : low <= x <= high}`` in state space."""

    low: np.ndarray
    high: np.ndarray

    def __post_init__(self) -> None:
        low = np.asarray(self.low, dtype=np.float64).reshape(-1)
        high = np.asarray(self.high, dtype=np.float64).reshape(-1)
        if low.shape != high.shape:
            raise ValueError(f"box low has {low.size} entries but high has {high.size}")
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise ValueError(f"box bounds must be finite, got low={low}, high={high}")
        bad = np.nonzero(low >= high)[0]
        if bad.size:
            i = int(bad[0])
            raise ValueError(
                f"box needs low < high in every coordinate; coordinate {i} has "
                f"low={low[i]} >= high={high[i]}"
            )
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @property
    def dim(self) -> int:
        return int(self.low.size)

    def contains(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x)
        return np.all((x >= self.low) & (x <= self.high), axis=-1)


class System(ABC):
    """An autonomous ODE with an asymptotically stable equilibrium (or equilibrium set).

    Subclasses set ``name``, ``state_names``, ``equilibrium`` and ``region`` and implement
    :meth:`f`; :meth:`W` defaults to ``|x - x_e|^2``.
    """

    name: str = "system"
    #: Human-readable description of where the model's data come from.
    source: str = ""

    def __init__(self, state_names: Sequence[str], equilibrium: np.ndarray, region: Box):
        self.state_names = list(state_names)
        self.equilibrium = np.asarray(equilibrium, dtype=np.float64).reshape(-1)
        self.region = region
        if len(self.state_names) != self.equilibrium.size or region.dim != self.equilibrium.size:
            raise ValueError(
                f"{self.name}: {len(self.state_names)} state names, equilibrium of length "
                f"{self.equilibrium.size} and region of dim {region.dim} must agree"
            )

    @property
    def dim(self) -> int:
        return int(self.equilibrium.size)

    @abstractmethod
    def f(self, x):
        """Vector field, batched: ``(N, dim) -> (N, dim)``."""

    def W(self, x):
        """Zubov weight, batched: ``(N, dim) -> (N,)``. Default ``|x - x_e|^2``."""
        d = x - self.equilibrium_like(x)
        return (d * d).sum(-1)

    def equilibrium_like(self, x):
        """The equilibrium as an array of ``x``'s kind (numpy, or torch on x's device/dtype)."""
        if xp_of(x) is np:
            return self.equilibrium
        cache = self.__dict__.setdefault("_xe_cache", {})
        key = (x.device, x.dtype)
        if key not in cache:
            import torch

            cache[key] = torch.as_tensor(self.equilibrium, dtype=x.dtype, device=x.device)
        return cache[key]

    def f_and_W(self, x):
        """``(f(x), W(x))`` together; systems whose ``W`` needs ``f`` override this to share work.

        The solvers call this once per stage, so it is the hot path.
        """
        return self.f(x), self.W(x)

    def unstable_event(self):
        """The system's own "stop as unstable" rule, or ``None`` (the default: no rule).

        A system whose stability notion ends some trajectories early (NE39 ``no_slip``: a
        pole slip) returns a callable mapping a batch of states ``(N, dim)`` (numpy or
        torch) to a bool mask ``(N,)``; both solvers evaluate it after every accepted step
        and stop the samples it flags with ``Status.POLE_SLIP`` (V = 1). With ``None`` they
        skip the check entirely. It must be cheap: it runs in the solver's hot loop.
        """
        return None

    def numba_rhs(self) -> "NumbaRhs | None":
        """The system's compiled right-hand side (:class:`NumbaRhs`), or ``None`` (default).

        A system that returns one gets Algorithm 1's compiled per-sample kernel
        (:mod:`zubov_exp.solvers.kernel`) by default on the CPU; without it
        :func:`~zubov_exp.solvers.zubov_values` runs the torch batch path. The hook must
        describe the same ``f``, ``W`` and unstable event as :meth:`f_and_W` and
        :meth:`unstable_event` (tests/test_kernel.py compares the kernel with the scipy
        reference per system). Systems generated from equations can emit ``fn`` as numba
        source (scalar loops over ``y[i]``, results into ``out[i]``).
        """
        return None

    def check_states(self, x, what: str = "x0") -> np.ndarray:
        """Validate a batch of states and return it as a float64 ``(N, dim)`` numpy array.

        A single state of shape ``(dim,)`` is promoted to ``(1, dim)``. Raises ``ValueError``
        naming the bad shape or the first non-finite entry.
        """
        from zubov_exp.checks import state_batch

        return state_batch(x, self.dim, self.state_names, what, f"system '{self.name}'")

    def describe(self) -> dict:
        """What identifies the system in data-set and cache keys (JSON). Computed floats
        enter as :func:`key_floats`, so that the keys do not depend on the CPU."""
        return {
            "name": self.name,
            "dim": self.dim,
            "state_names": self.state_names,
            "equilibrium": key_floats(self.equilibrium),
            "region_low": key_floats(self.region.low),
            "region_high": key_floats(self.region.high),
            "source": self.source,
        }

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, dim={self.dim})"
