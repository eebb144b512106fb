"""Three-phase bus faults on the New England 39-bus system (classical model).

A bolted three-phase fault at bus ``k`` forces :math:`V_k = 0`. The fault-on model is the
swing equation of :mod:`zubov_exp.systems.ne39` with the reduced admittance
:math:`Y^{f} = G^{f} + jB^{f}` obtained by deleting bus ``k`` from the augmented network
before the Kron reduction (:func:`zubov_exp.systems.ne39.reduced_admittance`). ``Pm``, ``E``,
``H`` and ``D`` are those of the pre-fault system. The fault is cleared at ``t_clear``
without any switching, so the post-fault network equals the pre-fault one and the returned
state is an initial condition for the pre-fault system ``system.f``.
"""

from __future__ import annotations

import numbers

import numpy as np

from zubov_exp.systems.ne39 import NE39, reduced_admittance, swing_params, swing_rhs


def fault_on_params(system: NE39, bus: int) -> dict:
    """Swing parameters of ``system`` with bus ``bus`` shorted to ground."""
    Yf = reduced_admittance(int(bus))
    return swing_params(system.E, system.Pm, system.H, system.D, Yf.real, Yf.imag)


def _check_bus(system: NE39, bus) -> int:
    buses = [int(b) for b in system.bus_ids]
    if isinstance(bus, bool) or not isinstance(bus, numbers.Integral) or int(bus) not in buses:
        raise ValueError(
            f"ne39 fault: bus must be one of the case's bus numbers {buses[0]}..{buses[-1]} "
            f"(internal generator nodes cannot be faulted), got {bus!r}"
        )
    return int(bus)


def simulate_fault(system: NE39, bus: int, t_clear: float, *, rtol: float = 1e-10,
                   atol: float = 1e-10) -> np.ndarray:
    """Post-fault state after a three-phase fault at ``bus`` cleared after ``t_clear`` s.

    Integrates :math:`\\dot x = f^{f}(x)` from ``system.equilibrium`` over
    :math:`[0, t_{clear}]` with scipy's DOP853.

    Parameters
    ----------
    system : NE39
        The pre-/post-fault system (either equilibrium variant, any damping).
    bus : int
        Faulted bus, a bus number of ``case39`` (1..39).
    t_clear : float
        Fault duration in seconds, ``>= 0``; ``0`` returns the equilibrium.
    rtol, atol : float
        Integrator tolerances.

    Returns
    -------
    numpy.ndarray
        The 20-state at clearing, ordered ``[omega_1, delta_1, ..., omega_10, delta_10]``.
    """
    from scipy.integrate import solve_ivp

    if not isinstance(system, NE39):
        raise TypeError(f"simulate_fault needs an NE39 system, got {type(system).__name__}")
    bus = _check_bus(system, bus)
    try:
        t_clear = float(t_clear)
    except (TypeError, ValueError):
        raise ValueError(f"ne39 fault: t_clear must be a number of seconds, got {t_clear!r}") from None
    if not np.isfinite(t_clear) or t_clear < 0:
        raise ValueError(f"ne39 fault: t_clear must be finite and >= 0 s, got {t_clear!r}")
    x0 = system.equilibrium.copy()
    if t_clear == 0.0:
        return x0
    p = fault_on_params(system, bus)
    sol = solve_ivp(lambda _t, y: swing_rhs(y, p), (0.0, t_clear), x0, method="DOP853",
                    rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover
        raise RuntimeError(f"ne39 fault at bus {bus}: integration failed: {sol.message}")
    return sol.y[:, -1].copy()
