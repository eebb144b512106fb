"""Post-fault grid systems: the pre-fault network, or the pre-fault network minus a branch.

With ``Pm`` fixed and constant-admittance loads, removing a branch changes the network
losses, so :math:`\\sum_i (P_{m,i} - P_{e,i}(\\delta)) \\ne 0` for every :math:`\\delta`: the
swing system has no fixed point, and a settled trajectory drifts as
:math:`\\delta_i = \\delta^*_i + \\Delta t`, :math:`\\omega_i = \\omega_0 + \\Delta` with the
steady frequency offset :math:`\\Delta` solving

.. math:: P_{m,i} - D_i \\Delta / \\omega_0 - P_{e,i}(\\delta^*) = 0, \\quad i = 1..m

(m equations in m - 1 angle differences and :math:`\\Delta`). In the frame rotating at
:math:`\\Delta`, :math:`\\hat\\delta = \\delta - \\Delta t`, :math:`\\hat\\omega = \\omega - \\Delta`,
the swing equations are those of the grid (:class:`~zubov_exp.systems.grid.SwingGrid`) with
:math:`P_m - D \\Delta / \\omega_0` in place of :math:`P_m` (``P_e`` depends on angle
differences only), autonomous again, and :math:`(\\omega_0, \\delta^*)` is an equilibrium
(a line of common shifts, as before the fault). :class:`PostFaultGrid` is that system,
with :math:`\\delta^*` picked on the line so that its inertia-weighted centre of angle (COI)
equals the pre-fault one; :meth:`PostFaultGrid.from_absolute` maps a state of the
non-rotating frame at time ``t`` (e.g. the state at clearing) into it.
"""

from __future__ import annotations

import numpy as np

from zubov_exp.systems.base import Box, key_floats
from zubov_exp.systems.grid import SwingGrid, check_no_island, electrical_power, find_branch, require_grid, swing_params


class PostFaultGrid(SwingGrid):
    """A grid after a fault cleared by opening branch ``tripped_branch``, in the rotating frame.

    Parameters
    ----------
    base : SwingGrid
        The pre-fault system: ``E``, ``Pm``, ``H``, ``D`` are kept.
    tripped_branch : int
        Row of the case's branch table (see :func:`~zubov_exp.systems.grid.find_branch`).
    stability : str, optional
        The stability notion of the result (default: that of ``base``).

    Attributes
    ----------
    freq_offset : float
        :math:`\\Delta` in rad/s: the frequency of the settled post-fault system is
        :math:`\\omega_0 + \\Delta`.
    Pm_fixed : (m,) array
        The machines' mechanical power (that of ``base``); ``Pm`` is the effective one.
    """

    def __init__(self, base: SwingGrid, tripped_branch: int, stability: str | None = None):
        # the base's numbers (a copy in the asked stability notion), then the new network
        self.__dict__.update(base.with_stability(stability or base.stability).__dict__)
        self._describe_case = base._describe_case
        self.tripped_branch = int(tripped_branch)
        f, t = (int(v) for v in self.network.branches[self.tripped_branch])
        self.tripped_line = (f, t)
        self.name = f"{base.name}_trip_{f}_{t}"
        Y = self.reduced_admittance(None, self.tripped_branch)
        self.G, self.B = Y.real.copy(), Y.imag.copy()
        self.Pm_fixed = base.Pm.copy()
        delta, self.freq_offset = self._steady_drift(base)
        self.Pm = self.Pm_fixed - self.D * self.freq_offset / self.omega0
        self.delta0 = delta
        x0 = np.empty(self.dim)
        x0[0::2], x0[1::2] = self.omega0, delta
        shift = x0 - base.equilibrium
        self.equilibrium = x0
        self.region = Box(base.region.low + shift, base.region.high + shift)
        for cache in ("_xe_cache", "_stab_cache"):  # derived from the equilibrium: rebuild
            self.__dict__.pop(cache, None)
        self._params = {None: swing_params(self.E, self.Pm, self.H, self.D, self.G, self.B,
                                           self.omega0)}
        self._check_stable()

    def _steady_drift(self, base: SwingGrid) -> tuple[np.ndarray, float]:
        """Solve for :math:`(\\delta^*, \\Delta)` with the COI of :math:`\\delta^*` held at the
        base's."""
        from scipy.optimize import root

        Hw = self.H / self.H.sum()
        coi0 = Hw @ base.delta0
        n = len(self.H)
        w0 = self.omega0

        def fun(u):
            d, Delta = u[:n], u[n]
            r = np.append(self.Pm_fixed - self.D * Delta / w0
                          - electrical_power(d, self.E, self.G, self.B), Hw @ d - coi0)
            J = np.zeros((n + 1, n + 1))
            x = np.empty(2 * n)
            x[0::2], x[1::2] = w0, d
            # d Pe / d delta = -J_swing[omega rows, delta cols] / (omega0 / 2H)
            J[:n, :n] = self.jacobian(x)[0::2, 1::2] * (2.0 * self.H / w0)[:, None]
            J[:n, n] = -self.D / w0
            J[n, :n] = Hw
            return r, J

        sol = root(fun, np.append(base.delta0, 0.0), jac=True, method="hybr",
                   options={"xtol": 1e-13})
        resid = np.abs(fun(sol.x)[0]).max()
        if resid > 1e-10:
            raise ValueError(f"{base.name} post-fault network without branch {self.tripped_line}: "
                             f"no steady state found (residual {resid:.3g}: {sol.message})")
        return sol.x[:n].copy(), float(sol.x[n])

    def _check_stable(self) -> None:
        ev = np.linalg.eigvals(self.jacobian(self.equilibrium))
        rest = np.sort(ev.real)[:-1]  # the largest is the zero of the common shift
        if rest.max() >= 0:
            raise ValueError(f"{self.name}: the post-fault network without branch "
                             f"{self.tripped_line}: its equilibrium is not stable (eigenvalue "
                             f"real part {rest.max():.3g})")

    def describe(self) -> dict:
        out = super().describe()
        out.update(tripped_line=list(self.tripped_line), freq_offset=key_floats(self.freq_offset),
                   Pm_fixed=key_floats(self.Pm_fixed))
        return out


#: The name of :class:`PostFaultGrid` from when only NE39 had post-fault systems.
PostFaultNE39 = PostFaultGrid


def post_fault_system(system, tripped_line=None, *, stability: str | None = None) -> SwingGrid:
    """The system after clearing: ``system`` itself (no trip, same stability notion), a copy of
    it in another ``stability`` notion, or a :class:`PostFaultGrid` without ``tripped_line``.

    ``tripped_line`` is a pair of bus numbers of the case, e.g. ``(16, 17)``; a branch that
    does not exist or whose loss islands the network raises ``ValueError``.
    """
    require_grid(system, "post_fault_system")
    if tripped_line is None:
        if stability is None or stability == getattr(system, "stability", None):
            return system
        return system.with_stability(stability)
    index = find_branch(system, tripped_line)
    check_no_island(system, index)
    return PostFaultGrid(system, index, stability)
