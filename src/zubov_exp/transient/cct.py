"""Critical clearing time (CCT) of a fault on a grid (NE39 or any SwingGrid), three ways.

The CCT is the largest clearing time ``t_c`` whose post-fault trajectory from the state at
clearing :math:`x_f(t_c)` is stable in the no-slip sense (:mod:`.criterion`). Each method
brackets it between a stable and an unstable ``t_c`` and returns the bracket's midpoint
once the bracket is no wider than ``tol``:

- ``"time_domain"`` (the reference): each ``t_c`` is one fault-on run
  (:func:`~zubov_exp.systems.grid.simulate_fault`) and one post-fault run judged by
  :func:`~zubov_exp.transient.criterion.no_slip_verdict` (scipy DOP853); the ``n_grid``
  clearing times of ``t_range`` are tried upward until the first unstable one, then the
  bracket is bisected. The scan matters: stability need not be monotone in ``t_c`` (a fault
  at bus 39 is unstable for t_c in about (1.33, 1.8) s and stable again at 2 s), and the
  CCT is the first switch.
- ``"zubov"``: Algorithm 1 in the no-slip notion on the post-fault states of a whole grid
  of ``n_grid`` clearing times in one batched :func:`~zubov_exp.zubov_values` call
  (stable = ``Status.CONVERGED``), then a grid of ``n_grid`` inside the bracket, and so on
  (one call per level).
- ``"nn"``: a trained ``V_NN``'s verdict ``model.predict_doa(x, level)`` on the states
  of the fault-on trajectory, on the same first grid, then on two levels of
  ``n_refine`` (6) points; only for a post-fault system the model was trained on (no trip,
  same system name and dimension). The trajectory is integrated only as far as the search
  needs: a compiled Dormand--Prince march
  (:class:`~zubov_exp.transient.faults.FaultOnMarch`) first up to a pole slip (a machine
  :data:`SLIP` rad from its equilibrium angle, by when the CCT has nearly always passed),
  further only for a case still stable there. :func:`critical_clearing_times`
  searches many faults at once: one march call and one ``V_NN`` call per round for all of
  them (three rounds, usually). A state outside the model's region (``model.in_region``,
  the box it was trained on) is unstable, as ``predict_doa`` calls it: the network only
  extrapolates there, so the CCT errs early, not late. ``details`` counts such states
  (``n_outside_region``; per level ``outside_model_region``).

Every method looks for the first stable-to-unstable switch; ``zubov`` and ``nn`` record in
``details`` the grid points beyond it that are stable again (``contradictions``).
"""

from __future__ import annotations

import numbers
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from zubov_exp.transient.criterion import STABLE, UNDECIDED, UNSTABLE, no_slip_verdict
from zubov_exp.transient.faults import FaultCase, fault_case

METHODS = ("time_domain", "zubov", "nn")
#: Algorithm 1's settings for ``zubov``: those of the shipped NE39 study (conf/experiment/ne39).
DEFAULT_M, DEFAULT_ALPHA = 250.0, 0.08
#: ``time_domain``: clearing times of the first scan (runs stop at the first unstable one).
TIME_DOMAIN_GRID = 16
#: ``nn``: the longest first march of a fault-on trajectory (s), and its tolerance.
NN_CHUNK, NN_RTOL = 2.0, 1e-6
#: ``nn``: the first march of a fault-on trajectory stops once a machine has slipped this far
#: (rad, from the centre of angle) from its equilibrium angle. The first unstable grid point
#: nearly always lies before (for the study's ten cases every time); where it does not, the
#: case marches on in another round, so the result does not depend on it (1.5 rad cost a
#: round more here; 2-3.1 rad the same time).
SLIP = np.pi
#: ``status``: found, or why not.
OK, UNSTABLE_AT_START, STABLE_AT_END, UNDECIDED_RUN = ("ok", "unstable_at_start",
                                                       "stable_at_end", "undecided")


@dataclass
class CCTResult:
    """A CCT and how it was found.

    ``cct`` (s) is the midpoint of ``bracket = (last stable t_c, first unstable t_c)``, NaN
    unless ``status == "ok"``: ``"unstable_at_start"`` (already unstable at
    ``t_range[0]``), ``"stable_at_end"`` (still stable at ``t_range[1]``) or
    ``"undecided"`` (a time-domain run stayed undecided; ``details["undecided_t"]``).
    ``n_runs``: post-fault simulations (``time_domain``), Algorithm 1 samples (``zubov``)
    or ``V_NN`` evaluations (``nn``); ``n_calls``: batched calls (``zubov``: one per level).
    ``wall_time`` (s) covers everything, fault-on trajectory included; ``details`` splits
    it where that helps (``seconds_fault_on``).
    """

    cct: float
    bracket: tuple[float, float]
    status: str
    method: str
    fault_bus: int
    tripped_line: tuple[int, int] | None
    tol: float
    n_runs: int
    n_calls: int
    wall_time: float
    details: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = asdict(self)
        out["bracket"] = list(self.bracket)
        out["tripped_line"] = None if self.tripped_line is None else list(self.tripped_line)
        return out


def two_level_grid(lo: float, hi: float, tol: float) -> int:
    """The fewest points per level for which two levels bring ``[lo, hi]`` down to ``tol``:
    level 0 has spacing ``w / (n - 1)``, level 1 puts ``n`` points inside that bracket,
    spacing ``w / ((n - 1)(n + 1))``; so ``n^2 - 1 >= w / tol``."""
    w = hi - lo
    n = max(2, int(np.ceil(np.sqrt(w / tol + 1.0))))
    while w / ((n - 1) * (n + 1)) > tol:  # guard the float rounding of the square root
        n += 1
    return n


def refine_grid(lo: float, hi: float, tol: float, n_grid: int) -> int:
    """The fewest points per refinement level for which two such levels bring the first
    level's bracket (``(hi - lo) / (n_grid - 1)`` wide) down to ``tol``."""
    w = (hi - lo) / (n_grid - 1)
    n = max(1, int(np.ceil(np.sqrt(w / tol))) - 1)
    while w / (n + 1) ** 2 > tol:  # guard the float rounding of the square root
        n += 1
    return n


def _check_range(t_range, tol) -> tuple[float, float, float]:
    try:
        lo, hi = (float(v) for v in t_range)
    except (TypeError, ValueError):
        raise ValueError(f"t_range must be two clearing times (lo, hi) in s, got {t_range!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo <= 0:
        raise ValueError(f"t_range must be finite clearing times with 0 < lo < hi s, got {t_range!r}")
    if hi <= lo:
        raise ValueError(f"t_range is empty: need lo < hi, got {t_range!r}")
    if isinstance(tol, bool) or not isinstance(tol, numbers.Real) or not 0 < tol < hi - lo:
        raise ValueError(f"tol must be a number of seconds in (0, {hi - lo:g}) (the range's "
                         f"width), got {tol!r}")
    return lo, hi, float(tol)


def critical_clearing_time(system, fault_bus, tripped_line=None, method: str = "time_domain",
                           model=None, tol: float = 1e-3, **options) -> CCTResult:
    """The CCT of a bolted fault at ``fault_bus`` cleared with or without ``tripped_line``.

    Parameters
    ----------
    system : SwingGrid
        The pre-fault grid (NE39 or any other) at its equilibrium (its ``D``; its stability notion is
        ignored: the CCT is always judged in the no-slip notion).
    fault_bus : int
        A bus number of the grid's case file (NE39: 1..39). ``tripped_line``: ``(a, b)``, a
        branch at that bus, opened at clearing (``None``: the post-fault network is the
        pre-fault one).
    method : {"time_domain", "zubov", "nn"}
    model : V_NN (``zx.load_model(folder)``) or a model folder, for ``method="nn"``.
    tol : float
        Width of the final bracket (s).
    **options
        Those of :func:`critical_clearing_times` (``t_range``, ``level``, ``n_grid``, ...).
    """
    return critical_clearing_times(system, [(fault_bus, tripped_line)], method, model, tol,
                                   **options)[0]


def critical_clearing_times(system, cases, method: str = "time_domain", model=None,
                            tol: float = 1e-3, *, t_range=(0.01, 2.0), level: float = 0.99,
                            n_grid: int | None = None, n_refine: int | None = None,
                            M: float = DEFAULT_M,
                            alpha: float | None = DEFAULT_ALPHA, delta_I: float = 1e-6,
                            solver_kwargs: dict | None = None, settle: float = 1e-3,
                            t_max: float = 200.0, nn_chunk: float = NN_CHUNK,
                            nn_rtol: float = NN_RTOL) -> list[CCTResult]:
    """:func:`critical_clearing_time` of each ``(fault_bus, tripped_line)`` of ``cases``.

    ``time_domain`` and ``zubov`` search one case after another. ``nn`` searches them all
    together: one fault-on march for all cases and one ``V_NN`` call per round (a contingency
    list screened at once); each result's ``wall_time`` is then the batch's divided by the
    number of cases (``details["batch_cases"]``, ``details["batch_wall_time"]``).

    Parameters
    ----------
    t_range : (lo, hi)
        Clearing times searched, ``0 < lo < hi``.
    level : float
        ``nn``: the verdict level of ``model.predict_doa``.
    n_grid : int, optional
        Clearing times per level (``zubov``, ``nn``: one batched Algorithm 1 or V_NN call
        per level; ``time_domain``: the first level's grid, scanned upward). Default:
        ``zubov`` and ``nn`` the smallest grid that reaches ``tol`` in two levels
        (:func:`two_level_grid`: 45 for the default range),
        ``time_domain`` 16.
    n_refine : int, optional
        ``zubov``, ``nn``: clearing times per level after the first. Default: ``zubov``
        ``n_grid`` (two levels: one Algorithm 1 batch costs about the same for 10 or 45
        states), ``nn`` the fewest that reach ``tol`` in two more levels
        (:func:`refine_grid`: 6 for the defaults; three levels of 45 + 6 + 6 states per
        case took 8 % less time than two of 45 + 45 here in float64, and about as long in
        float32).
    M, alpha, delta_I, solver_kwargs
        ``zubov``: Algorithm 1's parameters and extra :func:`~zubov_exp.zubov_values`
        keyword arguments.
    settle, t_max
        ``time_domain``: the verdict's return ball and the longest post-fault run (s).
    nn_chunk, nn_rtol
        ``nn``: the first march covers at most ``nn_chunk`` s (default: the whole range; it
        stops at the pole slip), with ``rtol = atol = nn_rtol`` (its error, about 1e-5 at
        1e-6, is far below what moves a verdict by a millisecond: the CCTs at 1e-4 and at
        1e-9 are equal for the ten no-trip cases of the study).
    """
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"method must be one of {list(METHODS)}, got {method!r}")
    lo, hi, tol = _check_range(t_range, tol)
    n_grid, n_refine = _check_grids(method, lo, hi, tol, n_grid, n_refine)
    for key, v in (("nn_chunk", nn_chunk), ("nn_rtol", nn_rtol)):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not 0 < v < np.inf:
            raise ValueError(f"{key} must be a positive number, got {v!r}")
    checked = [fault_case(system, bus, line) for bus, line in _case_list(cases)]
    if method == "nn":
        return _nn_results(checked, _check_model(model, checked), lo, hi, tol, level, n_grid,
                           n_refine, chunk=float(nn_chunk), rtol=float(nn_rtol))
    out = []
    for case in checked:  # one case after another
        start = time.perf_counter()
        if method == "time_domain":
            found = _time_domain(case, lo, hi, tol, n_grid, settle=settle, t_max=t_max)
        else:
            found = _zubov(case, lo, hi, tol, n_grid, n_refine,
                           dict(M=M, alpha=alpha, delta_I=delta_I, **(solver_kwargs or {})))
        out.append(_result(case, method, tol, found, time.perf_counter() - start))
    return out


def _check_grids(method: str, lo: float, hi: float, tol: float, n_grid, n_refine
                 ) -> tuple[int, int]:
    """``n_grid`` and ``n_refine`` checked, or their defaults for ``method`` (see
    :func:`critical_clearing_times`)."""
    if n_grid is None:
        n_grid = TIME_DOMAIN_GRID if method == "time_domain" else two_level_grid(lo, hi, tol)
    if isinstance(n_grid, bool) or not isinstance(n_grid, numbers.Integral) or n_grid < 2:
        raise ValueError(f"n_grid must be an integer >= 2, got {n_grid!r}")
    n_grid = int(n_grid)
    if n_refine is None:
        n_refine = refine_grid(lo, hi, tol, n_grid) if method == "nn" else n_grid
    if isinstance(n_refine, bool) or not isinstance(n_refine, numbers.Integral) or n_refine < 1:
        raise ValueError(f"n_refine must be an integer >= 1, got {n_refine!r}")
    return n_grid, int(n_refine)


def _nn_results(checked: list[FaultCase], model, lo, hi, tol, level, n_grid, n_refine, *,
                chunk: float, rtol: float) -> list[CCTResult]:
    """The ``nn`` CCTs of all ``checked`` cases in one lockstep search (:func:`_nn_many`);
    each result's ``wall_time`` is the batch's share, ``details`` its levels and the batch's
    counts."""
    start = time.perf_counter()
    found, info = _nn_many(checked, model, lo, hi, tol, level, n_grid, n_refine, chunk=chunk,
                           rtol=rtol)
    wall = (time.perf_counter() - start) / len(checked)
    batch = {**info, "batch_cases": len(checked), "batch_wall_time": wall * len(checked)}
    return [_result(c, "nn", tol, (f[0], f[1], f[2], len(f[3]), {
        "levels": f[3], "n_outside_region": sum(lv["outside_model_region"] for lv in f[3]),
        **batch}), wall) for c, f in zip(checked, found)]


def _case_list(cases) -> list[tuple]:
    try:
        items = list(cases)
    except TypeError:
        items = None
    if not items or any(not isinstance(c, (tuple, list)) or len(c) != 2 for c in items):
        raise ValueError(f"cases must be a non-empty list of (fault_bus, tripped_line or None) "
                         f"pairs, got {cases!r}")
    return [(c[0], c[1]) for c in items]


def _result(case: FaultCase, method: str, tol: float, found, wall: float) -> CCTResult:
    bracket, status, n_runs, n_calls, details = found
    cct = 0.5 * (bracket[0] + bracket[1]) if status == OK else float("nan")
    return CCTResult(float(cct), (float(bracket[0]), float(bracket[1])), status, method,
                     case.bus, case.tripped_line, tol, int(n_runs), int(n_calls), wall, details)


def _time_domain(case: FaultCase, lo, hi, tol, n_grid, *, settle, t_max):
    from zubov_exp.systems.grid import simulate_fault

    post = case.post("no_slip")
    runs = []

    def verdict(tc):
        x = FaultCase.cleared(post, simulate_fault(case.system, case.bus, tc), tc)
        v = no_slip_verdict(post, x, settle=settle, t_max=t_max)
        runs.append({"t_clear": tc, "verdict": v.verdict, "reason": v.reason, "t": v.t})
        return v.verdict

    def done(bracket, status, **extra):
        return bracket, status, len(runs), len(runs), {"runs": runs, **extra}

    # scan the zubov method's first grid upward to the first unstable t_c, then bisect
    a = None
    for tc in np.linspace(lo, hi, n_grid):
        v = verdict(float(tc))
        if v == UNDECIDED:
            return done((lo, hi) if a is None else (a, float(tc)), UNDECIDED_RUN, undecided_t=float(tc))
        if v == UNSTABLE:
            break
        a = float(tc)
    else:
        return done((lo, hi), STABLE_AT_END)
    if a is None:
        return done((lo, hi), UNSTABLE_AT_START)
    b = float(tc)
    while b - a > tol:
        mid = 0.5 * (a + b)
        v = verdict(mid)
        if v == UNDECIDED:
            return done((a, b), UNDECIDED_RUN, undecided_t=mid)
        a, b = (mid, b) if v == STABLE else (a, mid)
    return done((a, b), OK)


def _linspace(a: float, b: float, n: int) -> np.ndarray:
    """``np.linspace(a, b, n)`` for floats ``a < b`` and ``n >= 2``, the same bits (its
    arithmetic: ``arange(n) * ((b - a) / (n - 1)) + a``, the last point ``b``), without its
    generic-argument overhead (a tenth of a lockstep search's Python time)."""
    y = np.arange(n, dtype=np.float64)
    y *= (b - a) / (n - 1)
    y += a
    y[-1] = b
    return y


def _grid_search(judge, lo, hi, tol, n_grid, n_refine=None):
    """Bracket the switch on grids: ``n_grid`` points on ``[lo, hi]``, then ``n_refine``
    (default ``n_grid``) inside the bracket found, until it is no wider than ``tol``. ``judge(t)`` returns the
    stable mask of the clearing times ``t`` (one call per level) and a dict to record.
    Returns ``(bracket, status, n_points, levels)``; a level records the stable points
    beyond its first unstable one as ``contradictions``."""
    return _grid_search_many(lambda ts, ids: [judge(ts[0])], 1, lo, hi, tol, n_grid, n_refine)[0]


def _grid_search_many(judge, n_cases, lo, hi, tol, n_grid, n_refine=None):
    """:func:`_grid_search` for ``n_cases`` searches in lockstep: ``judge(ts, ids)`` gets the
    clearing times of each search still open (``ids``) and returns a ``(stable, info)`` per
    search, so that one call can judge every open search's level at once. Levels after the
    first put ``n_refine`` points in the bracket (default ``n_grid``)."""
    n_refine = n_grid if n_refine is None else n_refine
    a, b = [float(lo)] * n_cases, [float(hi)] * n_cases  # Python lists: a level has at
    first = _linspace(lo, hi, n_grid)  # most ~50 points, where numpy's per-call cost rules
    grids = {i: first for i in range(n_cases)}  # (read only: one array for every search)
    levels = [[] for _ in range(n_cases)]
    n_points, found = [0] * n_cases, [None] * n_cases
    while grids:
        ids = sorted(grids)
        for i, (stable, info) in zip(ids, judge([grids[i] for i in ids], ids)):
            t = grids.pop(i).tolist()
            n_points[i] += len(t)
            levels[i].append({"t_clear": t, **info})
            stable = np.asarray(stable, dtype=bool).tolist()
            if len(levels[i]) > 1:  # the known ends of the bracket join the grid
                t, stable = [a[i], *t, b[i]], [True, *stable, False]
            if all(stable):
                found[i] = STABLE_AT_END
                continue
            j = stable.index(False)
            contra = [tj for tj, sj in zip(t[j:], stable[j:]) if sj]
            if contra:
                levels[i][-1]["contradictions"] = contra
            if j == 0:
                found[i] = UNSTABLE_AT_START
                continue
            a[i], b[i] = t[j - 1], t[j]
            if b[i] - a[i] <= tol:
                found[i] = OK
                continue
            grids[i] = _linspace(a[i], b[i], n_refine + 2)[1:-1]
    return [((a[i], b[i]), found[i], n_points[i], levels[i]) for i in range(n_cases)]


def _zubov(case: FaultCase, lo, hi, tol, n_grid, n_refine, zkw):
    from zubov_exp.solvers import Status, zubov_values

    t0 = time.perf_counter()
    post = case.post("no_slip")
    traj = case.fault_on(hi)
    t_fault = time.perf_counter() - t0

    def judge(t):
        res = zubov_values(post, FaultCase.cleared(post, traj(t), t), **zkw)
        status = np.asarray(res.status)
        return status == Status.CONVERGED, {
            "V": np.asarray(res.V).tolist(), "status": [Status(int(v)).name for v in status]}

    bracket, status, n, levels = _grid_search(judge, lo, hi, tol, n_grid, n_refine)
    return bracket, status, n, len(levels), {"levels": levels, "seconds_fault_on": t_fault}


def _check_model(model, cases: list[FaultCase]):
    if model is None:
        raise ValueError("method='nn' needs model= (zx.load_model(folder) or a model folder)")
    if isinstance(model, (str, Path)):
        from zubov_exp.models import load_model

        model = load_model(model)
    for case in cases:
        if case.tripped_line is not None:
            raise ValueError(f"method='nn' judges the post-fault system the model was trained "
                             f"on; tripping {case.tripped_line} changes it (use 'zubov' or "
                             "'time_domain')")
    system = cases[0].system
    name, dim = getattr(model, "system", None), getattr(model, "dim", None)
    if name != system.name or dim != system.dim:
        raise ValueError(f"method='nn': the model was trained on system {name!r} (dim {dim}), "
                         f"not on {system.name!r} (dim {system.dim})")
    return model


def _nn_many(cases: list[FaultCase], model, lo, hi, tol, level, n_grid, n_refine, *, chunk,
             rtol):
    """The ``nn`` searches of several cases together: their fault-on trajectories are marched
    (:class:`~zubov_exp.transient.faults.FaultOnMarch`) first ``chunk`` seconds, then, for
    the cases still stable there, to the end of the range, and every ``V_NN`` verdict of a
    round is one ``model.predict_doa`` call over all cases. A case stops marching at its
    first unstable grid point: the search needs no state beyond it (the grid points after it
    are not judged, so ``contradictions`` count only those inside the chunk it was found in;
    ``judged`` says how many were)."""
    from zubov_exp.transient.faults import FaultOnMarch

    march = FaultOnMarch(cases, rtol=rtol, atol=rtol)
    n_calls = [0]

    def verdicts(points):
        """``V_NN`` verdicts of ``[(case, times)]`` in one call (a state outside the model's
        region is unstable, ``predict_doa``'s default); also flags those states."""
        x = march.states_flat(points)
        n_calls[0] += 1
        stable = np.asarray(model.predict_doa(x, level, outside="unstable"), dtype=bool)
        out = ~np.asarray(model.in_region(x), dtype=bool)
        edges = np.cumsum([0] + [len(t) for _, t in points]).tolist()
        parts = list(zip(edges[:-1], edges[1:]))
        return [stable[u:v] for u, v in parts], [out[u:v] for u, v in parts]

    def judge(ts, ids):
        stable = {i: [] for i in ids}  # verdicts of the grid points judged so far, in order
        n_out = {i: 0 for i in ids}
        open_ = dict(zip(ids, ts))
        while open_:
            ends = {}  # march on the cases that need more of their trajectory: first up to
            for i, t in open_.items():  # a pole slip (or ``chunk`` s), then to the grid's end
                if t[-1] > march.frontier[i]:
                    first = march.frontier[i] == 0
                    ends.setdefault((float(min(t[-1], chunk) if first else t[-1]), first),
                                    []).append(i)
            for (end, first), group in ends.items():
                march.advance(group, end, slip=SLIP if first else None)
            points = []
            for i, t in open_.items():
                j = len(stable[i])
                k = j + int(np.searchsorted(t[j:], march.frontier[i], side="right"))
                if k > j:
                    points.append((i, t[j:k]))
            if points:
                for (i, _), st, ou in zip(points, *verdicts(points)):
                    stable[i].extend(st.tolist())
                    n_out[i] += int(ou.sum())
            for i in [i for i in open_ if len(stable[i]) == len(open_[i]) or False in stable[i]]:
                del open_[i]  # all judged, or the first unstable point is known
        out = []
        for i, t in zip(ids, ts):  # grid points not judged count as unstable
            st = stable[i] + [False] * (len(t) - len(stable[i]))
            out.append((st, {"stable": st, "judged": len(stable[i]),
                             "outside_model_region": n_out[i]}))
        return out

    found = _grid_search_many(judge, len(cases), lo, hi, tol, n_grid, n_refine)
    return found, {"level": level, "marches": march.n_runs, "predict_calls": n_calls[0],
                   "fault_on_end": march.frontier.tolist(), "rtol": rtol,
                   "seconds_fault_on": march.seconds / len(cases)}
