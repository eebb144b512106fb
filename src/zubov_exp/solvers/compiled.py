"""Algorithm 1 with a fused, optionally ``torch.compile``-d step (opt-in: ``compile=True``).

Same stopping rules as :mod:`zubov_exp.solvers.batched` (both call
:func:`zubov_exp.solvers.rules.decide`), but organised for few, large
kernels instead of some sixty small torch operations per step:

* the step is written out per tableau, with the Butcher coefficients as Python floats (zero
  entries skipped), and fused with the acceptance test, the step-size controller and every
  stopping rule into one function; ``torch.compile`` (inductor, dynamic batch size) turns it
  into a few C++ (or GPU) kernels, and ``unroll`` steps run per call;
* finished samples are frozen in place (their outputs recorded at the step they finished)
  and the batch is compacted only every ``check_every`` calls, when at least
  ``compact_fraction`` of it has finished: one host synchronisation per ``check_every``
  calls instead of two or three per step.

The arithmetic is that of :class:`zubov_exp.solvers.rk.BatchedRK` up to round-off (the
fused kernels may reorder or contract operations), so results agree with the default path to
within the integration tolerance, not to the bit; the default path stays the reference for
the committed results. Without a working compiler the same fused function runs eagerly
(``compile="auto"`` falls back with a warning; ``compile=True`` raises).
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import torch

from zubov_exp.solvers.batched import Outputs
from zubov_exp.solvers.choices import SOLVERS
from zubov_exp.solvers.result import ZubovParams, ZubovResult
from zubov_exp.solvers.rk import StepController
from zubov_exp.solvers.rules import decide, step_failed
from zubov_exp.solvers.tableau import Tableau, get_tableau
from zubov_exp.systems.base import System

_CACHE: dict = {}


def _lincomb(coefs, K):
    """``sum_j c_j K_j`` over the nonzero ``c_j`` (Python floats), left to right."""
    acc = None
    for c, k in zip(coefs, K):
        if c == 0.0:
            continue
        term = k * c
        acc = term if acc is None else acc + term
    return acc


def make_fused_step(system: System, tab: Tableau, rtol: float, atol: float,
                    params: ZubovParams, controller: StepController | None = None,
                    unroll: int = 1):
    """The fused Algorithm 1 step: ``state -> state`` for ``unroll`` trial steps.

    ``state`` = ``(y, k1, t, h, chunk_end, nsteps, active, z_r, t_r, st_r, n_r)``; rows with
    ``active`` False are left unchanged and the ``*_r`` records hold each sample's outputs
    from the step at which it finished.
    """
    ctl = controller or StepController()
    d = system.dim
    s = tab.stages
    a = [[float(v) for v in row[:i]] for i, row in enumerate(tab.a)]
    b = [float(v) for v in tab.b]
    e = [float(v) for v in tab.e]
    expo = 1.0 / (min(tab.order, tab.error_order) + 1)
    M, delta_I, dT, t_max, x_max = params.M, params.delta_I, params.dT, params.t_max, params.x_max
    xe_np = np.asarray(system.equilibrium, dtype=np.float64)
    fsal = tab.fsal
    event = system.unstable_event()  # the system's own early stop (None: no check)

    def rhs(y):
        fx, w = system.f_and_W(y[:, :d])
        return torch.cat([fx, w[:, None]], dim=1)

    def one(y, k1, t, h, chunk_end, nsteps, active, z_r, t_r, st_r, n_r):
        xe = torch.as_tensor(xe_np, dtype=y.dtype, device=y.device)
        remaining = chunk_end - t
        hits = h >= remaining
        h_try = torch.where(hits, remaining, h)
        hc = h_try[:, None]
        K = [k1]
        for i in range(1, s):
            K.append(rhs(y + hc * _lincomb(a[i], K)))
        y_new = y + hc * _lincomb(b, K)
        err_vec = hc * _lincomb(e, K)
        scale = torch.maximum(y.abs(), y_new.abs()) * rtol + atol
        err = (err_vec / scale).pow(2).mean(-1).sqrt()
        k_new = K[s - 1] if fsal else rhs(y_new)
        bad_eval = ~torch.isfinite(err)
        err = torch.nan_to_num(err, nan=float("inf"))
        accept = (err <= 1.0) & active
        a2 = accept[:, None]
        y = torch.where(a2, y_new, y)
        k1 = torch.where(a2, k_new, k1)
        arrived = accept & hits
        t = torch.where(accept, torch.where(hits, chunk_end, t + h_try), t)
        fac = (ctl.safety * err.clamp_min(1e-300).pow(-expo)).clamp(ctl.factor_min, ctl.factor_max)
        h_next = torch.where(arrived, torch.maximum(h, h_try * fac), h_try * fac)
        h = torch.where(active, h_next, h)
        nsteps = nsteps + accept.to(nsteps.dtype)

        z = y[:, d]
        dev_x = (y[:, :d] - xe).abs().amax(1)
        failed = step_failed(h, t)
        at_chunk = arrived & (t == chunk_end)
        slipped = event(y[:, :d]) if event is not None else False
        done, st = decide(z, k1[:, d], dev_x, t, at_chunk, failed, bad_eval, slipped,
                          M, delta_I, t_max, x_max)
        chunk_end = torch.where(at_chunk, chunk_end + dT, chunk_end)
        done = done & active
        st = st.to(st_r.dtype)
        z_r = torch.where(done, z, z_r)
        t_r = torch.where(done, t, t_r)
        st_r = torch.where(done, st, st_r)
        n_r = torch.where(done, nsteps, n_r)
        active = active & ~done
        return y, k1, t, h, chunk_end, nsteps, active, z_r, t_r, st_r, n_r

    def fused(*state):
        for _ in range(unroll):
            state = one(*state)
        return state

    return fused, rhs


def _compiled(fn, mode):
    """``torch.compile`` with dynamic batch size, or ``None`` when it cannot be used."""
    try:
        return torch.compile(fn, dynamic=True, fullgraph=True, mode=mode)
    except Exception as exc:  # pragma: no cover - depends on the platform
        warnings.warn(f"torch.compile unavailable ({exc}); running the fused step eagerly", stacklevel=2)
        return None


def integrate_fused(system: System, x0: np.ndarray, params: ZubovParams, *,
                    method=SOLVERS["batched"].method, rtol=SOLVERS["batched"].rtol,
                    atol=SOLVERS["batched"].atol, device="cpu", compile: bool | str = "auto",
                    unroll=4, check_every=2, compact_fraction=0.25, progress=None) -> ZubovResult:
    """Run Algorithm 1 on the rows of ``x0`` with the fused step (see the module docstring)."""
    if compile not in (True, False, "auto"):
        raise ValueError(f"compile must be True, False or 'auto', got {compile!r}")
    start = time.perf_counter()
    dev = torch.device(device)
    tab = get_tableau(method)
    if tab.e3 is not None:  # the fused step knows one error estimate; it would ignore e3
        raise ValueError(f"integrate_fused has no step for method={method!r} (two error "
                         "estimates); use 'dopri5' or 'tsit5', or the kernel / torch path")
    N = x0.shape[0]

    key = (id(system), tab.name, rtol, atol, params, unroll, bool(compile), dev.type)
    step, fused, rhs = _fused_step(key, system, tab, rtol, atol, params, unroll, compile)
    state = _initial_state(rhs, tab, x0, params, rtol, atol, dev)
    idx = torch.arange(N, device=dev)
    out = _Outputs(N, dev)

    n_done_reported = 0
    calls = 0
    while idx.numel():
        try:
            state = step(*state)
        except Exception as exc:
            if step is fused or compile is True:
                raise
            warnings.warn(f"torch.compile failed ({type(exc).__name__}: {exc}); "
                          "running the fused step eagerly", stacklevel=2)
            step = fused
            _CACHE[key] = (step, fused, rhs, system)
            continue
        calls += 1
        if calls % check_every:
            continue
        active = state[6]
        n_active = int(active.sum())
        n_rows = idx.numel()
        finished = n_rows - n_active
        if progress is not None and finished > n_done_reported:
            progress(finished - n_done_reported)
            n_done_reported = finished
        if n_active == 0:
            out.flush(idx, torch.arange(n_rows, device=dev), state)
            break
        if finished >= compact_fraction * n_rows and n_active >= 2:
            out.flush(idx, (~active).nonzero().squeeze(1), state)
            keep = active.nonzero().squeeze(1)
            state = tuple(v[keep] for v in state)
            idx = idx[keep]
            n_done_reported = 0

    return ZubovResult.from_arrays(
        out.z.cpu().numpy(), out.status.cpu().numpy(), out.t.cpu().numpy(),
        out.steps.cpu().numpy(), params, solver=f"batched-{method}-fused",
        wall_time=time.perf_counter() - start,
    )


def _fused_step(key: tuple, system: System, tab: Tableau, rtol: float, atol: float,
                params: ZubovParams, unroll: int, compile: bool | str):
    """``(step, fused, rhs)`` for ``key``, built once per process: ``fused`` is
    :func:`make_fused_step`'s function and ``step`` its compiled form (``fused`` itself
    without ``compile``, or with ``compile="auto"`` when torch.compile is unavailable)."""
    if key not in _CACHE:
        fused, rhs = make_fused_step(system, tab, rtol, atol, params, unroll=unroll)
        step = fused
        if compile:
            step = _compiled(fused, None) or fused
            if step is fused and compile is True:
                raise RuntimeError("compile=True but torch.compile is unavailable")
        _CACHE[key] = (step, fused, rhs, system)  # the system kept alive: its id stays unique
    step, fused, rhs, _ = _CACHE[key]
    return step, fused, rhs


def _initial_state(rhs, tab: Tableau, x0: np.ndarray, params: ZubovParams, rtol: float,
                   atol: float, dev: torch.device) -> tuple:
    """The fused step's ``state`` at t = 0: every row active, its first step size that of
    :meth:`BatchedRK.initial_step <zubov_exp.solvers.rk.BatchedRK.initial_step>`."""
    from zubov_exp.solvers.rk import BatchedRK

    dt = torch.float64
    N, d = x0.shape[0], x0.shape[1]
    rk = BatchedRK(tab, rhs, rtol=rtol, atol=atol)
    y = torch.zeros((N, d + 1), dtype=dt, device=dev)
    y[:, :d] = torch.as_tensor(x0, dtype=dt, device=dev)
    k1 = rhs(y)
    t = torch.zeros(N, dtype=dt, device=dev)
    chunk_end = torch.full((N,), params.dT, dtype=dt, device=dev)
    h = rk.initial_step(y, k1, torch.full((N,), params.dT, dtype=dt, device=dev))
    nsteps = torch.zeros(N, dtype=torch.int64, device=dev)
    active = torch.ones(N, dtype=torch.bool, device=dev)
    z_r = torch.zeros(N, dtype=dt, device=dev)
    t_r = torch.zeros(N, dtype=dt, device=dev)
    st_r = torch.full((N,), -1, dtype=torch.int8, device=dev)
    n_r = torch.zeros(N, dtype=torch.int64, device=dev)
    return (y, k1, t, h, chunk_end, nsteps, active, z_r, t_r, st_r, n_r)


class _Outputs(Outputs):
    """The batched path's result arrays, filled from the fused step's record tensors."""

    def flush(self, idx: torch.Tensor, rows: torch.Tensor, state: tuple) -> None:
        """Copy the records (``state[7:]``) of these rows of the batch (original numbers
        ``idx[rows]``)."""
        gi = idx[rows]
        self.z[gi] = state[7][rows]
        self.t[gi] = state[8][rows]
        self.status[gi] = state[9][rows]
        self.steps[gi] = state[10][rows]
