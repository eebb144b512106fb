"""Algorithm 1 solvers: the compiled per-sample kernel and the batched torch integrator (ours),
and the scipy reference."""

from __future__ import annotations

import numpy as np

from zubov_exp.checks import require_positive
from zubov_exp.solvers.choices import SOLVERS
from zubov_exp.solvers.result import Status, ZubovParams, ZubovResult
from zubov_exp.solvers.tableau import get_tableau
from zubov_exp.systems.base import System


def zubov_values(
    system: System,
    x0,
    *,
    M: float,
    alpha: float | None = None,
    delta_I: float = 1e-6,
    solver: str = "auto",
    method: str | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    dT: float = 1.0,
    t_max: float = 1e4,
    x_max: float = 1e6,
    device: str = "cpu",
    batch_size: int | None = None,
    t_eval=None,
    progress=False,
    compile: bool | str = False,
    executor=None,
) -> ZubovResult:
    """Algorithm 1 of Kang, Sun & Xu: ``V(x) = tanh(alpha I(x))`` at every row of ``x0``.

    Parameters
    ----------
    system : System
        From :func:`zubov_exp.load_system`.
    x0 : array_like, shape (N, dim) or (dim,)
        Initial states; must be finite.
    M, alpha, delta_I : float
        Stopping level of z (V = 1 beyond it), scale of V (default ``20 / M``), and the
        convergence threshold on ``dz/dt``.
    solver : {"auto", "compiled", "batched", "scipy"}
        ``auto`` (default): ``compiled`` where the system has a numba right-hand side
        (:meth:`System.numba_rhs`), ``device`` is "cpu" and ``compile`` is off (with or
        without ``t_eval``); ``batched`` otherwise (a GPU, the fused step).
        ``compiled``: each sample marched start to stop by the numba kernel of
        :mod:`zubov_exp.solvers.kernel`, samples spread over numba's threads
        (``NUMBA_NUM_THREADS``); the first call in a checkout compiles it for the system
        (cached on disk). ``batched``: all samples at once in torch float64. Both take the
        same pairs with the same error control (``method`` "dop853", "dopri5" or "tsit5";
        with the same ``method`` they agree to round-off) at default rtol 1e-8, atol 1e-10;
        the default pair is DOP853 8(5,3) for ``compiled`` (fewer right-hand sides than
        dopri5 for the same tolerances on smooth trajectories: benchmarks/README.md, issue
        25) and dopri5 for ``batched`` (the stages' solver; the fused step of ``compile``
        has no DOP853). ``scipy``: ``solve_ivp`` per sample (``method`` default "DOP853",
        rtol = atol = 1e-12). The defaults live in
        :data:`zubov_exp.solvers.choices.SOLVERS`; every solver applies the stopping rules
        of :mod:`zubov_exp.solvers.rules`.
    dT, t_max, x_max : float
        Chunk length of Algorithm 1, time cap (V = 1 when hit), divergence bound.
    device : str
        torch device of the batched solver ("cpu", "cuda").
    batch_size : int, optional
        Split ``x0`` into batches of this many rows (bounds memory).
    t_eval : array_like, optional
        Sorted times >= 0 at which to record ``(x, z)`` along each trajectory (every
        solver; each steps onto these times as onto its chunk ends).
    progress : bool or callable
        ``True`` shows a progress bar (points per second, ETA); a callable is called with
        the number of samples that just finished (to drive an outer bar).
    compile : bool or "auto"
        ``batched`` only: the fused step of :mod:`zubov_exp.solvers.compiled`
        (``torch.compile``-d; ``"auto"`` runs it eagerly where compilation fails). Faster,
        equal to the default path up to round-off, not to the bit; the first call compiles
        (one to several minutes on 2 busy cores; cached on disk for later processes). With
        ``t_eval`` the default path runs (the fused one records no trajectories).
    executor : str, Executor or None
        Where the batches run (:mod:`zubov_exp.executors`): ``None``/``"serial"`` here,
        ``"dask"`` on a ``LocalCluster`` started for this call (closed at its end), or an
        :class:`~zubov_exp.executors.Executor` you keep open across calls. ``x0`` is cut into
        ``batch_size`` rows per task (default: 4 tasks per worker); the result equals serial
        with the same ``batch_size``, to the bit. The progress bar advances task by task.

    Returns
    -------
    ZubovResult
        ``V``, ``I`` (inf where not converged), ``converged``, ``status`` (see :class:`Status`)
        and, with ``t_eval``, ``x_eval`` and ``z_eval``.
    """
    if not isinstance(system, System):
        raise TypeError(f"system must be a zubov_exp System (see load_system), got {type(system).__name__}")
    if solver not in SOLVERS:
        raise ValueError(f"unknown solver {solver!r}; expected one of {list(SOLVERS)}")
    params = ZubovParams(M=M, alpha=alpha, delta_I=delta_I, dT=dT, t_max=t_max, x_max=x_max)
    x = system.check_states(x0)
    t_eval = _checked_options(rtol, atol, t_eval, batch_size)
    solver = _pick_solver(system, solver, method, compile, t_eval, device)

    if executor is not None and executor != "serial":
        from zubov_exp.executors import SerialExecutor, make_executor

        ex, owned = make_executor(executor)
        if not isinstance(ex, SerialExecutor):
            kw = dict(M=M, alpha=alpha, delta_I=delta_I, solver=solver, method=method, rtol=rtol,
                      atol=atol, dT=dT, t_max=t_max, x_max=x_max, device=device, t_eval=t_eval,
                      compile=compile)
            try:
                return _on_executor(ex, system, x, kw, batch_size, progress)
            finally:
                if owned:
                    ex.close()

    spec = SOLVERS[solver]
    method, rtol, atol = method or spec.method, rtol or spec.rtol, atol or spec.atol
    run = _runner(system, params, solver, method, rtol, atol, device, t_eval, compile)
    bar, update = _progress(progress, len(x), f"Algorithm 1 ({system.name}, {solver})")
    try:
        bs = batch_size or max(len(x), 1)
        parts = [run(x[i:i + bs], update) for i in range(0, len(x), bs)]
    finally:
        if bar is not None:
            bar.close()
    if not parts:
        return run(x, None)
    return parts[0] if len(parts) == 1 else ZubovResult.concatenate(parts)


def _checked_options(rtol, atol, t_eval, batch_size):
    """Refuse bad tolerances, ``t_eval`` and ``batch_size``; ``t_eval`` as a float array."""
    for name, v in (("rtol", rtol), ("atol", atol)):
        if v is not None:
            require_positive(name, v)
    if t_eval is not None:
        t_eval = np.asarray(t_eval, dtype=np.float64).reshape(-1)
        if not np.all(np.isfinite(t_eval)) or np.any(t_eval < 0) or np.any(np.diff(t_eval) <= 0):
            raise ValueError(f"t_eval must be finite, >= 0 and strictly increasing, got {t_eval}")
    if batch_size is not None and batch_size < 1:
        raise ValueError(f"batch_size must be a positive integer, got {batch_size!r}")
    return t_eval


def _pick_solver(system: System, solver: str, method, compile, t_eval, device: str) -> str:
    """The solver that runs: ``auto`` resolved (the kernel where it applies, else the torch
    path), after refusing the combinations no solver can do."""
    if compile not in (False, True, "auto"):
        raise ValueError(f"compile must be False, True or 'auto', got {compile!r}")
    if compile and solver not in ("batched", "auto"):
        raise ValueError(f"compile applies to solver='batched' only, got solver={solver!r}")
    if compile and t_eval is None and method is not None and get_tableau(method).e3 is not None:
        # the fused step (solvers/compiled.py) knows one error estimate only
        raise ValueError(f"compile has no fused step for method={method!r} (two error "
                         "estimates); use method='dopri5' or 'tsit5', or compile=False")
    if solver == "compiled" and device != "cpu":
        raise ValueError(f"solver='compiled' runs on the CPU, got device={device!r}; "
                         "use solver='batched'")
    if solver == "auto":
        solver = "batched"
        if not compile and device == "cpu" and system.numba_rhs() is not None:
            solver = "compiled"
    return solver


def _runner(system: System, params: ZubovParams, solver: str, method: str, rtol: float,
            atol: float, device: str, t_eval, compile):
    """``run(rows, progress_callback) -> ZubovResult`` of the chosen integrator."""
    if compile and t_eval is None:
        from zubov_exp.solvers.compiled import integrate_fused

        def run(xb, cb):
            return integrate_fused(system, xb, params, method=method,
                                   rtol=rtol, atol=atol, device=device,
                                   compile=compile, progress=cb)
    elif solver == "compiled":
        from zubov_exp.solvers.kernel import integrate_kernel

        def run(xb, cb):
            return integrate_kernel(system, xb, params, method=method, rtol=rtol, atol=atol,
                                    progress=cb, t_eval=t_eval)
    elif solver == "batched":
        from zubov_exp.solvers.batched import integrate_batched

        def run(xb, cb):
            return integrate_batched(system, xb, params, method=method,
                                     rtol=rtol, atol=atol, device=device,
                                     t_eval=t_eval, progress=cb)
    else:
        from zubov_exp.solvers.reference import integrate_reference

        def run(xb, cb):
            return integrate_reference(system, xb, params, method=method,
                                       rtol=rtol, atol=atol, t_eval=t_eval,
                                       progress=cb)
    return run


def _progress(progress, total: int, desc: str):
    """``(bar or None, callback or None)``: a tqdm bar for ``progress=True``, the caller's
    callable as it is, nothing for ``False``."""
    if callable(progress):
        return None, progress
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=total, unit="pt", desc=desc)
        return bar, bar.update
    return None, None


def _batch_task(task: tuple) -> ZubovResult:
    system, rows, kw = task
    return zubov_values(system, rows, **kw)


def _on_executor(ex, system: System, x: np.ndarray, kw: dict, batch_size: int | None,
                 progress) -> ZubovResult:
    """``zubov_values`` batch by batch on an executor, the parts put back in row order."""
    bs = batch_size or max(1, -(-len(x) // (4 * ex.parallelism)))
    tasks = [(system, x[i:i + bs], kw) for i in range(0, len(x), bs)] or [(system, x, kw)]
    bar, update = _progress(progress, len(x),
                            f"Algorithm 1 ({system.name}, {kw['solver']}, {ex.name})")
    parts: list = [None] * len(tasks)
    try:
        for j, res in ex.map_unordered(_batch_task, tasks):
            parts[j] = res
            if update is not None:
                update(len(tasks[j][1]))
    finally:
        if bar is not None:
            bar.close()
    return parts[0] if len(parts) == 1 else ZubovResult.concatenate(parts)


__all__ = ["SOLVERS", "Status", "ZubovParams", "ZubovResult", "zubov_values"]
