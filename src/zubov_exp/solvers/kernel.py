"""Algorithm 1 as a compiled per-sample kernel (numba), for systems with a numba right-hand side.

Why: the torch batch path (:mod:`zubov_exp.solvers.batched`) pays some sixty small tensor
operations per step whatever the batch, and its threads spin against each other on a busy
machine. Here each sample is marched on its own, start to stop, in compiled scalar loops:

* the embedded pair of :mod:`zubov_exp.solvers.tableau` (its coefficients passed in, default
  Dormand--Prince 8(5,3), ``SOLVERS["compiled"]``, with its second error estimate) with the
  error control of :class:`zubov_exp.solvers.rk.BatchedRK`: the same RMS norm over
  ``(x, z)``, the same first step, the same controller constants
  (:class:`~zubov_exp.solvers.rk.StepController`), the same step cut at chunk ends, and the
  stopping rules of :func:`zubov_exp.solvers.rules.decide` (compiled from the same source).
  The arithmetic is the torch path's up to the order of sums (round-off, not bits);
* the samples are spread over the threads with ``numba.prange`` in small chunks handed out
  as threads become free (``numba.parallel_chunksize``), so a thread that shares its core
  with another process does not hold the batch up: the other threads take its chunks;
* the right-hand side comes from the system (:meth:`System.numba_rhs`,
  :class:`~zubov_exp.systems.base.NumbaRhs`). numba cannot cache a function that takes
  another compiled function as an argument (the argument's type is that function), so the
  kernel is cloned per right-hand side with that function bound as a global, under a name
  made of a hash of the code it runs (:func:`_fingerprint`); ``cache=True`` then keeps the
  machine code in ``__pycache__`` and later processes load it. The first call in a fresh
  checkout compiles (tens of seconds per system), later processes load it in about a second.
"""

from __future__ import annotations

import contextlib
import hashlib
import marshal
import sys
import time
import types

import numba
import numpy as np
from numba import njit, prange

from zubov_exp.solvers.choices import SOLVERS
from zubov_exp.solvers.result import ZubovParams, ZubovResult
from zubov_exp.solvers.rk import StepController
from zubov_exp.solvers.rules import decide_nb, step_failed_nb
from zubov_exp.solvers.tableau import error_norm, get_tableau
from zubov_exp.systems.base import NumbaRhs, System

#: :func:`zubov_exp.solvers.tableau.error_norm` for numba scalars (the same source, compiled)
error_norm_nb = njit(cache=True)(error_norm)

#: samples per chunk handed to a free thread (small: a busy core holds back one chunk only)
CHUNK = 8

#: up to this many components (``dim + 1``) :func:`_stage_state` sums one component at a
#: time: for vdp's 3 and two_machine's 5 the vector loops' set-up cost more than their work
#: (1.7-1.8x per step); from kundur's 9 on the two orders cost the same, NE39's 21 1.16x
#: more as chains (one-off comparisons, one thread)
SMALL_N = 8


@contextlib.contextmanager
def torch_threads_kept():
    """Restore torch's thread count after the block. The kernel runs on numba's OpenMP
    threads, and starting them raises the OpenMP thread count that torch reads too (with
    ``OMP_NUM_THREADS=1``: 1 -> numba's thread count), so that torch work after Algorithm 1
    (V_NN of small batches, training) would run on more threads than it was given. Nothing
    to keep where torch is not imported."""
    torch = sys.modules.get("torch")
    threads = None if torch is None else torch.get_num_threads()
    try:
        yield
    finally:
        if threads is not None and torch.get_num_threads() != threads:
            torch.set_num_threads(threads)


@njit(cache=True)
def _no_event(y, p):  # pragma: no cover - compiled
    return False


@njit(cache=True, inline='always')
def _first_trial(y, k0, rtol, atol, yt):  # pragma: no cover - compiled
    """The first half of :meth:`BatchedRK.initial_step`: ``(h0, d1)``, and ``yt = y + h0 k0``
    (where the caller evaluates f once more)."""
    n = y.size
    d0 = 0.0
    d1 = 0.0
    for j in range(n):
        sc = atol + rtol * abs(y[j])
        d0 += (y[j] / sc) ** 2
        d1 += (k0[j] / sc) ** 2
    d0 = np.sqrt(d0 / n)
    d1 = np.sqrt(d1 / n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    for j in range(n):
        yt[j] = y[j] + h0 * k0[j]
    return h0, d1


@njit(cache=True, inline='always')
def _first_step(y, k0, k1, h0, d1, rtol, atol, inv_q1, h_max):  # pragma: no cover - compiled
    """The second half of :meth:`BatchedRK.initial_step` (``k1 = f(y + h0 k0)``), capped at
    ``h_max`` (one chunk)."""
    n = y.size
    d2 = 0.0
    for j in range(n):
        sc = atol + rtol * abs(y[j])
        d2 += ((k1[j] - k0[j]) / sc) ** 2
    d2 = np.sqrt(d2 / n) / h0
    dmax = max(d1, d2)
    if dmax <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(dmax, 1e-300)) ** inv_q1
    return min(min(100.0 * h0, h1), h_max)


@njit(cache=True, inline='always')
def _stage_state(y, K, A, r, h, yt):  # pragma: no cover - compiled
    """``yt = y + h sum_q A[r, q] K[q]``: where stage ``r`` evaluates f.

    The sum runs over ``q`` outside and the components inside: each component still adds
    its terms in the order ``q = 0, 1, ...`` (the same bits as one sum per component), but
    the inner loop is over contiguous, independent components, which the compiler
    vectorises, instead of one chain of dependent additions per component.

    Up to :data:`SMALL_N` components the sum runs the other way round (one component at a
    time, the same order of terms, so the same bits).

    Zero coefficients are skipped (here and in :func:`_propose`): a term ``0 * K`` adds a
    signed zero, which leaves a finite sum's bits as they are, and a non-finite stage still
    reaches the error norm through its nonzero coefficients. With the helpers inlined
    (``inline='always'``: no call and no array passing per stage) and the small-``n`` form,
    vdp's step went from 0.73 to 0.40 us of CPU (one thread, the same process, the same V
    bits and steps; ``benchmarks/README.md``), where the stage loops over three components
    are all there is; NE39, whose right-hand side is half or more of its step, gained 3 %."""
    n = y.size
    if n <= SMALL_N:  # a few components: one chain each, no vector loops to set up
        for j in range(n):
            acc = 0.0
            for q in range(r):
                a = A[r, q]
                if a != 0.0:
                    acc += a * K[q, j]
            yt[j] = y[j] + h * acc
        return
    for j in range(n):
        yt[j] = 0.0
    for q in range(r):
        a = A[r, q]
        if a != 0.0:  # zero for 20 of DOP853's 78 (see the docstring)
            for j in range(n):
                yt[j] += a * K[q, j]
    for j in range(n):
        yt[j] = y[j] + h * yt[j]


@njit(cache=True, inline='always')
def _propose(y, K, B, E, E3, has_e3, h, rtol, atol, yn, ea, e3a):  # pragma: no cover - compiled
    """``yn = y + h sum_q B[q] K[q]`` and the RMS error norm of the step (accept where
    <= 1): of ``h sum_q E[q] K[q]`` alone, or with ``has_e3`` DOP853's combination with
    the second estimate ``E3`` (:func:`zubov_exp.solvers.tableau.error_norm`). ``ea`` and
    ``e3a`` are scratch arrays of ``y``'s size; the sums are ordered as in
    :func:`_stage_state`."""
    n = y.size
    s = B.size
    for j in range(n):
        yn[j] = 0.0
        ea[j] = 0.0
        e3a[j] = 0.0
    for q in range(s):
        b = B[q]
        e = E[q]
        if b != 0.0 or e != 0.0:
            for j in range(n):
                yn[j] += b * K[q, j]
                ea[j] += e * K[q, j]
        if has_e3 and E3[q] != 0.0:
            e3 = E3[q]
            for j in range(n):
                e3a[j] += e3 * K[q, j]
    err = 0.0
    err3 = 0.0
    for j in range(n):
        yn[j] = y[j] + h * yn[j]
        sc = max(abs(y[j]), abs(yn[j])) * rtol + atol
        e = h * ea[j] / sc
        err += e * e
        if has_e3:
            e3 = h * e3a[j] / sc
            err3 += e3 * e3
    if has_e3:
        return error_norm_nb(err, err3, n)
    return np.sqrt(err / n)


@njit(cache=True, inline='always')
def _deviation(y, xe):  # pragma: no cover - compiled
    """``|x - x_e|_inf`` over the state part of ``y`` (NaN if any component is NaN)."""
    dev = 0.0
    for j in range(xe.size):
        a = abs(y[j] - xe[j])
        if a > dev or a != a:
            dev = a
            if a != a:
                break
    return dev


def _march_template(P, X0, xe, A, B, E, E3, has_e3, fsal, rtol, atol, expo, inv_q1, safety,
                    fmin, fmax, M, delta_I, dT, t_max, x_max, nwork, has_event, TE,
                    Z, T, S, NS, REC):  # pragma: no cover - compiled (cloned by _kernel_for)
    """Algorithm 1 on each row of ``X0``. ``TE``: the output times ``t_eval`` followed by
    ``inf`` (just ``[inf]`` without them); each sample steps onto its next output time as
    onto a chunk end and stores its augmented state in ``REC[i, ptr]`` (``(N, len(TE) - 1,
    d + 1)``, NaN-filled by the caller: NaN stays where a sample stopped before), as the
    torch path's recorder does."""
    N, d = X0.shape
    n = d + 1
    s = B.size
    n_out = TE.size - 1
    for i in prange(N):
        y = np.zeros(n)
        yn = np.empty(n)
        yt = np.empty(n)
        ea = np.empty(n)
        e3a = np.empty(n)
        K = np.empty((s, n))
        work = np.empty(max(nwork, 1))
        for j in range(d):
            y[j] = X0[i, j]
        _fn(y, P, K[0], work)
        h0, d1 = _first_trial(y, K[0], rtol, atol, yt)
        _fn(yt, P, K[1], work)
        h = _first_step(y, K[0], K[1], h0, d1, rtol, atol, inv_q1, dT)

        t = 0.0
        chunk_end = dT
        nsteps = 0
        ptr = 0
        if n_out > 0 and TE[0] == 0.0:
            for j in range(n):
                REC[i, 0, j] = y[j]
            ptr = 1
        while True:
            t_break = min(chunk_end, TE[ptr])
            remaining = t_break - t
            hits = h >= remaining
            h_try = remaining if hits else h
            for r in range(1, s):
                _stage_state(y, K, A, r, h_try, yt)
                _fn(yt, P, K[r], work)
            err = _propose(y, K, B, E, E3, has_e3, h_try, rtol, atol, yn, ea, e3a)
            bad_eval = not np.isfinite(err)
            if bad_eval:
                err = np.inf
            accept = err <= 1.0
            if accept:
                for j in range(n):
                    y[j] = yn[j]
                if fsal:
                    for j in range(n):
                        K[0, j] = K[s - 1, j]
                else:
                    _fn(y, P, K[0], work)
                t = t_break if hits else t + h_try
                nsteps += 1
            fac = min(max(safety * max(err, 1e-300) ** (-expo), fmin), fmax)
            arrived = accept and hits
            h = max(h, h_try * fac) if arrived else h_try * fac
            if arrived and t_break == TE[ptr]:
                for j in range(n):
                    REC[i, ptr, j] = y[j]
                ptr += 1

            failed = step_failed_nb(h, t)
            at_chunk = arrived and t == chunk_end
            slipped = has_event and _event(y, P)
            done, st = decide_nb(y[d], K[0, d], _deviation(y, xe), t, at_chunk, failed,
                                 bad_eval, slipped, M, delta_I, t_max, x_max)
            if at_chunk:
                chunk_end += dT
            if done:
                Z[i] = y[d]
                T[i] = t
                S[i] = st
                NS[i] = nsteps
                break


def _fingerprint(fn, seen=None) -> str:
    """A hash of the code ``fn`` (an njit dispatcher) runs: its bytecode and constants and,
    recursively, those of the njit functions it names, plus their source files' bytes."""
    seen = set() if seen is None else seen
    h = hashlib.sha1()
    py = getattr(fn, "py_func", fn)
    if id(py) in seen:
        return ""
    seen.add(id(py))
    h.update(marshal.dumps(py.__code__))
    try:
        with open(py.__code__.co_filename, "rb") as fh:
            h.update(fh.read())
    except OSError:  # generated code: its bytecode above is all there is
        pass
    names = set(py.__code__.co_names)
    for c in py.__code__.co_consts:
        if isinstance(c, types.CodeType):
            names |= set(c.co_names)
    for name in sorted(names):
        g = py.__globals__.get(name)
        if isinstance(g, numba.core.registry.CPUDispatcher):
            h.update(_fingerprint(g, seen).encode())
    return h.hexdigest()[:16]


_KERNELS: dict = {}


def _kernel_for(hook: NumbaRhs):
    """The march compiled for ``hook.fn`` and ``hook.event`` (cloned once per process)."""
    event = hook.event if hook.event is not None else _no_event
    key = (hook.fn, event)
    if key not in _KERNELS:
        tag = hashlib.sha1((_fingerprint(hook.fn) + _fingerprint(event)
                            + _fingerprint(_march_template)).encode()).hexdigest()[:16]
        g = dict(_march_template.__globals__, _fn=hook.fn, _event=event)
        py = types.FunctionType(_march_template.__code__, g, f"march_{tag}")
        py.__qualname__ = f"march_{tag}"
        py.__module__ = __name__
        _KERNELS[key] = njit(cache=True, parallel=True, fastmath=False, nogil=True)(py)
    return _KERNELS[key]


def integrate_kernel(system: System, x0: np.ndarray, params: ZubovParams, *,
                     method: str = SOLVERS["compiled"].method,
                     rtol: float = SOLVERS["compiled"].rtol,
                     atol: float = SOLVERS["compiled"].atol,
                     progress=None, hook: NumbaRhs | None = None,
                     chunk: int = CHUNK, t_eval: np.ndarray | None = None) -> ZubovResult:
    """Run Algorithm 1 on the rows of ``x0`` (validated, ``(N, dim)``) with the compiled kernel.

    ``hook`` defaults to ``system.numba_rhs()`` (a ``ValueError`` if the system has none).
    ``progress``, if given, is called with the number of samples that just finished (the
    batch then runs in about 20 parts). ``n_steps`` counts accepted steps, as in the torch
    path. ``t_eval`` (validated: finite, >= 0, increasing) records the trajectories at those
    times into ``x_eval`` and ``z_eval`` (NaN after a sample stopped), each sample stepping
    onto them as the torch path does, so that the steps, and the values to round-off, are
    that path's.
    """
    start = time.perf_counter()
    hook = system.numba_rhs() if hook is None else hook
    if hook is None:
        raise ValueError(f"system {system.name!r} has no numba right-hand side "
                         "(System.numba_rhs() is None); use solver='batched'")
    if not isinstance(chunk, int) or chunk < 1:
        raise ValueError(f"chunk must be a positive integer, got {chunk!r}")
    tab = get_tableau(method)
    ctl = StepController()
    kern = _kernel_for(hook)
    x0 = np.ascontiguousarray(x0, dtype=np.float64)
    N = x0.shape[0]
    Z = np.zeros(N)
    T = np.zeros(N)
    S = np.full(N, -1, dtype=np.int64)
    NS = np.zeros(N, dtype=np.int64)
    A = np.ascontiguousarray(tab.a, dtype=np.float64)
    B = np.ascontiguousarray(tab.b, dtype=np.float64)
    E = np.ascontiguousarray(tab.e, dtype=np.float64)
    E3 = np.zeros_like(E) if tab.e3 is None else np.ascontiguousarray(tab.e3, dtype=np.float64)
    expo = 1.0 / (min(tab.order, tab.error_order) + 1)
    xe = np.ascontiguousarray(system.equilibrium, dtype=np.float64)
    te = np.zeros(0) if t_eval is None else np.asarray(t_eval, dtype=np.float64).reshape(-1)
    TE = np.concatenate([te, [np.inf]])
    REC = np.full((N, te.size, x0.shape[1] + 1), np.nan)
    step = N if progress is None else max(chunk, -(-N // 20))
    with torch_threads_kept(), numba.parallel_chunksize(chunk):
        for i in range(0, N, step):
            sl = slice(i, min(i + step, N))
            kern(hook.params, x0[sl], xe, A, B, E, E3, tab.e3 is not None, bool(tab.fsal),
                 float(rtol), float(atol), expo, 1.0 / (tab.order + 1), ctl.safety, ctl.factor_min, ctl.factor_max,
                 float(params.M), float(params.delta_I), float(params.dT), float(params.t_max),
                 float(params.x_max), int(hook.work), hook.event is not None, TE,
                 Z[sl], T[sl], S[sl], NS[sl], REC[sl])
            if progress is not None:
                progress(sl.stop - sl.start)
    extra = {} if t_eval is None else dict(t_eval=te, x_eval=REC[:, :, :-1], z_eval=REC[:, :, -1])
    return ZubovResult.from_arrays(Z, S, T, NS, params, solver=f"compiled-{method}",
                                   wall_time=time.perf_counter() - start, **extra)
