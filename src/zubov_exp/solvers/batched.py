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

    rhs = _augmented_rhs(system)
    rk = BatchedRK(get_tableau(method), rhs, rtol=rtol, atol=atol, rhs_out=True)
    xe = torch.as_tensor(system.equilibrium, dtype=dt, device=dev)
    unstable_event = system.unstable_event()  # None: no such rule, no check

    # the active batch: one row per sample still running (idx: its original number)
    y = torch.zeros((N, d + 1), dtype=dt, device=dev)
    y[:, :d] = torch.as_tensor(x0, dtype=dt, device=dev)
    k1 = rhs(y)
    t = torch.zeros(N, dtype=dt, device=dev)
    chunk_end = torch.full((N,), dT, dtype=dt, device=dev)
    h = rk.initial_step(y, k1, torch.full((N,), dT, dtype=dt, device=dev))
    nsteps = torch.zeros(N, dtype=torch.int64, device=dev)
    idx = torch.arange(N, device=dev)

    out = Outputs(N, dev)
    rec = None if t_eval is None else _Recorder(t_eval, y, dev)

    while idx.numel():
        t_break = chunk_end if rec is None else rec.break_time(chunk_end)
        y, k1, t, h, accept, arrived, bad_eval = _attempt_step(rk, y, k1, t, h, t_break)
        nsteps += accept
        if rec is not None:
            rec.record(arrived, t_break, y, idx)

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

        n_done = out.retire(done, idx, z, t, st, nsteps)
        keep = (~done).nonzero().squeeze(1)
        y, k1, t, h, chunk_end, nsteps, idx = (
            v[keep] for v in (y, k1, t, h, chunk_end, nsteps, idx)
        )
        if rec is not None:
            rec.keep(keep)
        if progress is not None:
            progress(n_done)

    extra = {} if rec is None else rec.arrays(d)
    return ZubovResult.from_arrays(
        out.z.cpu().numpy(), out.status.cpu().numpy(), out.t.cpu().numpy(),
        out.steps.cpu().numpy(), params, solver=f"batched-{method}",
        wall_time=time.perf_counter() - start, **extra,
    )


def _augmented_rhs(system: System):
    """``(x, z) -> (f(x), W(x))`` on ``(n, dim + 1)`` rows; ``out`` receives the result
    (straight into the solver's stage buffer)."""
    d = system.dim

    def rhs(y: torch.Tensor, out: torch.Tensor | None = None) -> torch.Tensor:
        fx, w = system.f_and_W(y[:, :d])
        return torch.cat([fx, w[:, None]], dim=1, out=out)

    return rhs


def _attempt_step(rk: BatchedRK, y, k1, t, h, t_break):
    """One adaptive step of every active row, clipped to land on ``t_break``; rejected rows
    keep their state. Returns ``(y, k1, t, h, accept, arrived, bad_eval)``: ``arrived``
    rows were accepted on ``t_break``, ``bad_eval`` rows had a stage leave the domain of f
    (or overflow)."""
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
    return y, k1, t, h, accept, arrived, bad_eval


class Outputs:
    """The result arrays, indexed by the original sample number, filled as samples stop
    (also the fused path's, :mod:`zubov_exp.solvers.compiled`)."""

    def __init__(self, n: int, dev: torch.device):
        self.z = torch.zeros(n, dtype=torch.float64, device=dev)
        self.t = torch.zeros(n, dtype=torch.float64, device=dev)
        self.status = torch.full((n,), -1, dtype=torch.int8, device=dev)
        self.steps = torch.zeros(n, dtype=torch.int64, device=dev)

    def retire(self, done, idx, z, t, st, nsteps) -> int:
        """Store the ``done`` rows of the active batch; returns how many there were."""
        rows = done.nonzero().squeeze(1)
        gi = idx[rows]
        self.z[gi] = z[rows]
        self.t[gi] = t[rows]
        self.status[gi] = st[rows].to(torch.int8)
        self.steps[gi] = nsteps[rows]
        return int(rows.numel())


class _Recorder:
    """The augmented states at the times ``t_eval`` (NaN where a sample stopped before):
    each active row steps onto its next output time as onto a chunk end."""

    def __init__(self, t_eval: np.ndarray, y: torch.Tensor, dev: torch.device):
        dt = torch.float64
        self.t_eval = np.asarray(t_eval, dtype=np.float64)
        te = torch.as_tensor(self.t_eval, dtype=dt, device=dev)
        T = te.numel()
        self.te_pad = torch.cat([te, torch.tensor([float("inf")], dtype=dt, device=dev)])
        self.rec = torch.full((y.shape[0], T, y.shape[1]), float("nan"), dtype=dt, device=dev)
        self.ptr = torch.zeros(y.shape[0], dtype=torch.int64, device=dev)  # next output, per row
        if T and te[0] == 0:
            self.rec[:, 0] = y
            self.ptr += 1

    def break_time(self, chunk_end: torch.Tensor) -> torch.Tensor:
        """Where each row's next step must end: its chunk end or its next output time."""
        self.next_eval = self.te_pad[self.ptr]
        return torch.minimum(chunk_end, self.next_eval)

    def record(self, arrived, t_break, y, idx) -> None:
        """Store the rows that just arrived on their next output time."""
        at_eval = arrived & (t_break == self.next_eval)
        if at_eval.any():
            rows = at_eval.nonzero().squeeze(1)
            self.rec[idx[rows], self.ptr[rows]] = y[rows]
            self.ptr[rows] += 1

    def keep(self, keep: torch.Tensor) -> None:
        self.ptr = self.ptr[keep]

    def arrays(self, d: int) -> dict:
        rec_np = self.rec.cpu().numpy()
        return dict(t_eval=self.t_eval, x_eval=rec_np[:, :, :d], z_eval=rec_np[:, :, d])
