"""Initial states along a grid's fault-on trajectories: the region a CCT study's ``V_NN`` must know.

Any grid (:class:`~zubov_exp.systems.grid.SwingGrid`; the numbers below are NE39's).

A CCT by ``V_NN`` judges the states at clearing :math:`x_f(t_c)` of a fault-on trajectory.
Near the CCT those states lie far outside the box ``R`` of the paper's data: the faulted
machine runs 6-10 rad/s fast, the others 1-6 rad/s (Pm is fixed while the fault removes
load), and after a slow fault the angles have all drifted by several radians together
(``experiments/ne39_transient/README.md`` lists them). A network trained on ``R`` only
extrapolates there. :func:`fault_on_states` samples that region instead: for each fault of
``buses`` (bolted, as in :mod:`zubov_exp.systems.grid`; bus numbers of the case file) clearing times
``t = t_hi u^p`` (``u`` uniform, ``p < 1`` puts more of them late, near the stability
boundary) up to ``t_hi``, the first time any COI-relative angle has drifted ``angle_limit``
from its equilibrium value (or ``t_max``); a fraction ``1 - clean_fraction`` of the
states gets Gaussian noise, ``noise_omega`` (rad/s) on the speeds and ``noise_delta``
(rad) on the angles, times a uniform factor in (0, 1) per state, so the data covers a tube
around the trajectories rather than the lines alone.

The faults and starts are the experiment's choice: ``ne39_transient`` samples every bus,
each fault from 24 perturbed pre-fault states (so that the trajectories from the
equilibrium, those a CCT study judges, are not in the data); ``ne39_transient_holdout``
leaves the generator buses 30-39 out altogether (a hold-out by fault location).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zubov_exp.systems.grid import SwingGrid, angle_drift, fault_networks, fault_on_trajectory


@dataclass(frozen=True)
class FaultOnStates:
    """Sampled states ``x`` (N, 2m), the fault bus and clearing time of each, and the
    sampled range ``t_hi`` of each bus (of its first trajectory)."""

    x: np.ndarray
    bus: np.ndarray
    t_clear: np.ndarray
    t_hi: dict


def fault_on_states(system: SwingGrid, buses, n_per_bus: int, seed: int, *, t_max: float = 2.0,
                    angle_limit: float = np.pi, noise_omega: float = 1.0,
                    noise_delta: float = 0.15, clean_fraction: float = 0.25,
                    time_power: float = 0.7, starts: int = 1, start_omega: float = 0.0,
                    start_delta: float = 0.0) -> FaultOnStates:
    """``n_per_bus`` states per fault of ``buses`` (see the module docstring); the same
    arguments, the same states.

    ``starts > 1``: the states of each fault spread over ``starts`` fault-on trajectories
    from perturbed pre-fault states, the equilibrium plus Gaussian deviations of
    ``start_omega`` (rad/s) and ``start_delta`` (rad) per machine (a system not at rest when
    the fault hits), so that no trajectory is the one from the equilibrium itself.
    """
    if n_per_bus < 1 or starts < 1:
        raise ValueError(f"fault_on_states: n_per_bus and starts must be >= 1, got {n_per_bus} "
                         f"and {starts}")
    rng = np.random.default_rng(seed)
    xs, bs, ts, t_hi = [], [], [], {}
    grid = np.linspace(0.0, t_max, 2001)
    m = system.dim // 2
    for bus in buses:
        bus, _ = fault_networks(system, bus)  # a bus of the case (one-line error otherwise)
        counts = np.diff(np.linspace(0, n_per_bus, starts + 1).round().astype(int))
        for j, n in enumerate(counts):
            if n == 0 and j > 0:  # fewer states than starts (a small profile): no run
                continue
            x0 = system.equilibrium.copy()
            if starts > 1:
                x0[0::2] += rng.normal(0.0, start_omega, m)
                x0[1::2] += rng.normal(0.0, start_delta, m)
            traj = fault_on_trajectory(system, bus, t_max, x0=x0)
            drift = np.abs(angle_drift(traj(grid), system.H, system.equilibrium[1::2])).max(-1)
            far = np.flatnonzero(drift > angle_limit)
            hi = float(grid[far[0]]) if far.size else float(t_max)
            if j == 0:
                t_hi[int(bus)] = hi
            if n == 0:
                continue
            t = hi * rng.random(n) ** time_power
            x = traj(t)
            scale = rng.random((n, 1)) * (rng.random((n, 1)) >= clean_fraction)
            x[:, 0::2] += rng.normal(0.0, noise_omega, (n, m)) * scale
            x[:, 1::2] += rng.normal(0.0, noise_delta, (n, m)) * scale
            xs.append(x)
            bs.append(np.full(n, int(bus)))
            ts.append(t)
    return FaultOnStates(np.concatenate(xs), np.concatenate(bs), np.concatenate(ts), t_hi)
