"""Algorithm 1 of Kang, Sun & Xu on a whole batch at once (torch, float64, CPU or GPU).

Every sample integrates the augmented system ``x' = f(x), z' = W(x), z(0) = 0`` with its own
time and adaptive step. Its trajectory is cut into chunks of length ``dT``; at each chunk end
``k dT`` the sample stops as *converged* if ``dz/dt = W(x(k dT)) < delta_I`` (the paper's
``Delta z / Delta t`` over the last step, taken in the limit of a small step so that the rule
does not depend on the solver's step size). After every step it stops as *unstable* if
``z > M``, as *diverged* if ``|x - x_e|_inf > x_max`` or the state is not finite, and at a
chunk end past ``t_max`` as *capped* (V = 1: a cap never calls a sample stable). A system
that declares an unstable event (:meth:`System.unstable_event`, e.g. NE39's pole slip in the
``no_slip`` notion) also stops a sample as *pole slip* (V = 1) after the first step at which
it fires; systems without one skip that check. The rules are
:func:`zubov_exp.solvers.rules.decide`, shared with every other integrator. Samples that stop leave
the active batch, so the cost follows the slowest samples only in their number, not in the
whole batch.
"""

from __future__ import annotations

import time

import numpy as np
import torch

from zubov_exp.solvers.choices import SOLVERS
from zubov_exp.solvers.result import ZubovParams, ZubovResult
from zubov_exp.solvers.rk import BatchedRK
from zubov_exp.solvers.rules import decide, step_failed
from zubov_exp.solvers.tableau import get_tableau
from zubov_exp.systems.base import System


def integrate_batched(
    system: System,
    x0: np.ndarray,
    params: ZubovParams,
    *,
    method: str = SOLVERS["batched"].method,
    rtol: float = SOLVERS["batched"].rtol,
    atol: float = SOLVERS["batched"].atol,
    device: str = "cpu",
    t_eval: np.ndarray | None = None,
    progress=None,
) -> ZubovResult:
    """Run Algorithm 1 on the rows of ``x0`` (already validated, shape (N, dim)).

    ``progress``, if given, is called with the number of samples that just finished.
    """
    start = time.perf_counter()
    dev = torch.device(device)
    dt = torch.float64
    d = system.dim
    N = x0.shape[0]
    M, delta_I, dT = params.M, params.delta_I, params.dT

    def rhs(y: torch.Tensor, out: torch.Tensor | None = None) -> torch.Tensor:
        fx, w = system.f_and_W(y[:, :d])
        return torch.cat([fx, w[:, None]], dim=1, out=out)  # out: straight into the stage

    rk = BatchedRK(get_tableau(method), rhs, rtol=rtol, atol=atol, rhs_out=True)
    xe = torch.as_tensor(system.equilibrium, dtype=dt, device=dev)
    unstable_event = system.unstable_event()  # None: no such rule, no check

    y = torch.zeros((N, d + 1), dtype=dt, device=dev)
    y[:, :d] = torch.as_tensor(x0, dtype=dt, device=dev)
    k1 = rhs(y)
    t = torch.zeros(N, dtype=dt, device=dev)
    chunk_end = torch.full((N,), dT, dtype=dt, device=dev)
    h = rk.initial_step(y, k1, torch.full((N,), dT, dtype=dt, device=dev))
    nsteps = torch.zeros(N, dtype=torch.int64, device=dev)
    idx = torch.arange(N, device=dev)

    # Outputs, indexed by the original sample number.
    z_out = torch.zeros(N, dtype=dt, device=dev)
    t_out = torch.zeros(N, dtype=dt, device=dev)
    status_out = torch.full((N,), -1, dtype=torch.int8, device=dev)
    steps_out = torch.zeros(N, dtype=torch.int64, device=dev)

    traj = t_eval is not None
    if traj:
        te = torch.as_tensor(np.asarray(t_eval, dtype=np.float64), dtype=dt, device=dev)
        T = te.numel()
        te_pad = torch.cat([te, torch.tensor([float("inf")], dtype=dt, device=dev)])
        rec = torch.full((N, T, d + 1), float("nan"), dtype=dt, device=dev)
        ptr = torch.zeros(N, dtype=torch.int64, device=dev)
        if T and te[0] == 0:
            rec[:, 0] = y
            ptr += 1

    while idx.numel():
        next_eval = te_pad[ptr] if traj else None
        t_break = torch.minimum(chunk_end, next_eval) if traj else chunk_end
        remaining = t_break - t
        hits = h >= remaining
        h_try = torch.where(hits, remaining, h)

        y_new, err, k_new = rk.step(y, h_try, k1)
        bad_eval = ~torch.isfinite(err)  # a stage left the domain of f or overflowed
        err = torch.nan_to_num(err, nan=float("inf"))
        accept = err <= 1.0
        a2 = accept[:, None]
        y = torch.where(a2, y_new, y)
        k1 = torch.where(a2, k_new, k1)
        arrived = accept & hits
        t = torch.where(accept, torch.where(hits, t_break, t + h_try), t)
        fac = rk.controller.factor(err, rk.exponent)
        h = torch.where(arrived, torch.maximum(h, h_try * fac), h_try * fac)
        nsteps += accept

        if traj:
            at_eval = arrived & (t_break == next_eval)
            if at_eval.any():
                rows = at_eval.nonzero().squeeze(1)
                rec[idx[rows], ptr[rows]] = y[rows]
                ptr[rows] += 1

        z = y[:, d]
        dev_x = (y[:, :d] - xe).abs().amax(1)
        failed = step_failed(h, t)
        at_chunk = arrived & (t == chunk_end)
        slipped = unstable_event(y[:, :d]) if unstable_event is not None else False
        done, st = decide(z, k1[:, d], dev_x, t, at_chunk, failed, bad_eval, slipped,
                          M, delta_I, params.t_max, params.x_max)
        chunk_end = torch.where(at_chunk, chunk_end + dT, chunk_end)
        if not done.any():
            continue

        rows = done.nonzero().squeeze(1)
        gi = idx[rows]
        z_out[gi] = z[rows]
        t_out[gi] = t[rows]
        status_out[gi] = st[rows].to(torch.int8)
        steps_out[gi] = nsteps[rows]

        keep = (~done).nonzero().squeeze(1)
        y, k1, t, h, chunk_end, nsteps, idx = (
            v[keep] for v in (y, k1, t, h, chunk_end, nsteps, idx)
        )
        if traj:
            ptr = ptr[keep]
        if progress is not None:
            progress(int(rows.numel()))

    extra = {}
    if traj:
        rec_np = rec.cpu().numpy()
        extra = dict(t_eval=np.asarray(t_eval, dtype=np.float64), x_eval=rec_np[:, :, :d],
                     z_eval=rec_np[:, :, d])
    return ZubovResult.from_arrays(
        z_out.cpu().numpy(), status_out.cpu().numpy(), t_out.cpu().numpy(),
        steps_out.cpu().numpy(), params, solver=f"batched-{method}",
        wall_time=time.perf_counter() - start, **extra,
    )
