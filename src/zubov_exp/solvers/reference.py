"""Algorithm 1 with scipy's ``solve_ivp``, one sample at a time: the independent reference.

Same contract and stopping rules as :mod:`zubov_exp.solvers.batched`: chunks of length
``dT``, and at each chunk end :func:`zubov_exp.solvers.rules.decide` (the rules every
integrator shares) on the state there. Inside a chunk, the rules that need no chunk end --
``z > M``, ``|x - x_e|_inf > x_max`` and the system's own unstable event
(:meth:`System.unstable_event`, if it declares one) -- are scipy terminal events, so that
their crossing is located by scipy's root finder (the event's state sits on the threshold,
where ``decide``'s strict inequalities cannot be evaluated; the event names the status). It is the baseline for speed
and, with DOP853 at tight tolerances, for accuracy.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from zubov_exp.solvers.choices import SOLVERS
from zubov_exp.solvers.result import Status, ZubovParams, ZubovResult
from zubov_exp.solvers.rules import decide
from zubov_exp.systems.base import System


def _one(system: System, x0: np.ndarray, p: ZubovParams, method: str, rtol: float,
         atol: float, t_eval: np.ndarray | None):
    d = system.dim
    xe = system.equilibrium

    bad = [False]  # some evaluation in this chunk was not finite (decide's bad_eval)

    def rhs(_t, y):
        fx, w = system.f_and_W(y[None, :d])
        out = np.concatenate([fx[0], np.atleast_1d(w)[:1]])
        if not np.isfinite(out).all():
            bad[0] = True
        return out

    def above_M(_t, y):
        return y[d] - p.M

    def diverging(_t, y):
        return p.x_max - np.max(np.abs(y[:d] - xe))

    above_M.terminal = diverging.terminal = True
    events = [above_M, diverging]
    rule = system.unstable_event()
    if rule is not None:
        def slipped(_t, y):  # +1 while the rule holds off, -1 once it fires
            return -1.0 if bool(rule(y[None, :d])[0]) else 1.0

        slipped.terminal = True
        events.append(slipped)
    y = np.concatenate([x0, [0.0]])
    t, k, steps = 0.0, 0, 0
    rec = None
    if t_eval is not None:
        rec = np.full((t_eval.size, d + 1), np.nan)
        if t_eval.size and t_eval[0] == 0:
            rec[0] = y
    if rule is not None and slipped(0.0, y) < 0:  # starts beyond the rule: no crossing to find
        return 0.0, Status.POLE_SLIP, 0.0, 0, rec
    while True:
        t1 = (k + 1) * p.dT
        inside = np.zeros(0, dtype=int)
        if t_eval is not None:
            inside = np.nonzero((t_eval > t) & (t_eval <= t1))[0]
        ts = t_eval[inside] if inside.size else np.zeros(0)
        if not ts.size or ts[-1] != t1:
            ts = np.append(ts, t1)
        bad[0] = False
        sol = solve_ivp(rhs, (t, t1), y, method=method, rtol=rtol, atol=atol,
                        events=events, t_eval=ts)
        steps += sol.nfev
        if rec is not None and inside.size:
            got = min(inside.size, sol.y.shape[1])
            rec[inside[:got]] = sol.y.T[:got]
        if sol.status == 1:  # a terminal event
            ev = next(i for i, te in enumerate(sol.t_events) if te.size)
            status = (Status.EXCEEDED_M, Status.DIVERGED, Status.POLE_SLIP)[ev]
            return sol.y_events[ev][0][d], status, sol.t_events[ev][0], steps, rec
        if sol.status < 0:  # the step size collapsed: diverged if f was not finite ahead
            _, status = decide(y[d], np.inf, np.max(np.abs(y[:d] - xe)), t, False, True, bad[0],
                               False, p.M, p.delta_I, p.t_max, p.x_max)
            return y[d], Status(int(status)), t, steps, rec
        y = sol.y[:, -1]
        t, k = t1, k + 1
        _, w = system.f_and_W(y[None, :d])
        done, status = decide(y[d], float(np.atleast_1d(w)[0]), np.max(np.abs(y[:d] - xe)), t,
                              True, False, False, False, p.M, p.delta_I, p.t_max, p.x_max)
        if done:
            return y[d], Status(int(status)), t, steps, rec

def integrate_reference(system: System, x0: np.ndarray, params: ZubovParams, *,
                        method: str = SOLVERS["scipy"].method, rtol: float = SOLVERS["scipy"].rtol,
                        atol: float = SOLVERS["scipy"].atol,
                        t_eval: np.ndarray | None = None, progress=None) -> ZubovResult:
    """Run Algorithm 1 with ``solve_ivp`` on each row of ``x0`` in turn.

    ``n_steps`` counts right-hand-side evaluations here (scipy does not expose accepted steps).
    """
    start = time.perf_counter()
    te = None if t_eval is None else np.asarray(t_eval, dtype=np.float64)
    outs = []
    for x in x0:
        outs.append(_one(system, x, params, method, rtol, atol, te))
        if progress is not None:
            progress(1)
    z, status, t_final, steps, recs = zip(*outs) if outs else ([], [], [], [], [])
    extra = {}
    if te is not None:
        rec = np.stack(recs) if recs else np.zeros((0, te.size, system.dim + 1))
        extra = dict(t_eval=te, x_eval=rec[:, :, : system.dim], z_eval=rec[:, :, system.dim])
    return ZubovResult.from_arrays(z, [int(s) for s in status], t_final, steps, params,
                                   solver=f"scipy-{method}",
                                   wall_time=time.perf_counter() - start, **extra)
