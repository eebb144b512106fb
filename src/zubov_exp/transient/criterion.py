"""The time-domain reference: the no-slip verdict of one post-fault trajectory (scipy).

Angles are measured from the inertia-weighted centre of angle (COI) and compared with the
post-fault equilibrium in unwrapped angles (:func:`zubov_exp.systems.grid.angle_drift`):

- **unstable** as soon as some COI-relative angle has drifted more than :math:`2\\pi` from
  its equilibrium value (a pole slip; an event of the integrator, so the time is exact);
- **stable** once the trajectory has returned to that equilibrium: every angle difference
  :math:`\\delta_i - \\delta_1` within ``settle`` rad of its equilibrium value and every
  speed within ``settle`` rad/s of the equilibrium speed (inside this ball the
  linearisation, all of whose eigenvalues but the common shift's have real part below -0.4
  at NE39's D = 100, decays);
- **unstable** too if it settles in the same way on a :math:`2\\pi` copy of that
  equilibrium (angle differences within ``settle`` of theirs modulo :math:`2\\pi`, not in
  unwrapped angles): a group of machines slipped a pole together against the others. The
  COI test misses such a slip when the COI is dominated by one machine (NE39's machine 10,
  H = 500 s of 783 s: nine machines slipping together against it drift by only
  :math:`2\\pi \\cdot 500/783 = 4.0` rad from the COI). ``Verdict.reason`` says which rule
  decided;
- otherwise the run is extended, ``t_chunk`` seconds at a time up to ``t_max``, and an
  undecided end is reported as such (``"undecided"``), never guessed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zubov_exp.systems.grid import SwingGrid, angle_drift, swing_rhs

STABLE, UNSTABLE, UNDECIDED = "stable", "unstable", "undecided"


@dataclass(frozen=True)
class Verdict:
    """``verdict`` (``"stable"``, ``"unstable"`` or ``"undecided"``), the time it was
    reached (the end of the run when undecided), the number of right-hand sides and the
    rule that decided (``"returned"``, ``"pole_slip"``, ``"resynchronised"`` or ``"t_max"``)."""

    verdict: str
    t: float
    nfev: int
    reason: str


def no_slip_verdict(system: SwingGrid, x0, *, settle: float = 1e-3, t_chunk: float = 20.0,
                    t_max: float = 200.0, rtol: float = 1e-10, atol: float = 1e-10) -> Verdict:
    """Integrate ``system`` (the post-fault one) from ``x0`` with DOP853 and judge it."""
    from scipy.integrate import solve_ivp

    x0 = np.asarray(x0, dtype=np.float64).reshape(-1)
    p = system.params_for(x0)
    H, d_eq, w_eq = system.H, system.equilibrium[1::2], system.equilibrium[0::2]

    def drift(y):
        return np.abs(angle_drift(y, H, d_eq)).max()

    def differences(y):  # delta_i - delta_1 minus their equilibrium values
        e = y[1::2] - d_eq
        return e - e[0]

    def settled(y):  # at our equilibrium or one of its 2 pi copies, speeds settled
        wrapped = np.angle(np.exp(1j * differences(y)))
        return max(np.abs(wrapped).max(), np.abs(y[0::2] - w_eq).max())

    def slip(_t, y):
        return drift(y) - 2.0 * np.pi

    def back(_t, y):
        return settled(y) - settle

    slip.terminal = back.terminal = True
    slip.direction, back.direction = 1.0, -1.0

    def at_rest(t, y, nfev):
        if np.abs(differences(y)).max() <= settle:
            return Verdict(STABLE, t, nfev, "returned")
        return Verdict(UNSTABLE, t, nfev, "resynchronised")

    if slip(0.0, x0) > 0:
        return Verdict(UNSTABLE, 0.0, 0, "pole_slip")
    if settled(x0) <= settle:
        return at_rest(0.0, x0, 0)
    t, y, nfev = 0.0, x0, 0
    while t < t_max:
        t_end = min(t + t_chunk, t_max)
        sol = solve_ivp(lambda _t, v: swing_rhs(v, p), (t, t_end), y, method="DOP853",
                        rtol=rtol, atol=atol, events=(slip, back))
        nfev += sol.nfev
        if not sol.success:  # pragma: no cover - DOP853 on a smooth field
            raise RuntimeError(f"no-slip verdict: integration failed at t = {sol.t[-1]}: "
                               f"{sol.message}")
        if sol.t_events[0].size:
            return Verdict(UNSTABLE, float(sol.t_events[0][0]), nfev, "pole_slip")
        if sol.t_events[1].size:
            return at_rest(float(sol.t_events[1][0]), sol.y_events[1][0], nfev)
        t, y = t_end, sol.y[:, -1]
    return Verdict(UNDECIDED, t, nfev, "t_max")
