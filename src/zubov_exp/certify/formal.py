"""Formal certificate (2-D): ``{V_NN <= c}`` lies in the domain of attraction.

The proof (a Lyapunov argument; ``R`` the model's region box):

1. ``Omega = {x'Px <= r}`` is in the DOA: a quadratic Lyapunov function of the linearisation
   decreases on it, with the nonlinear remainder bounded rigorously (:mod:`.fields`).
2. ``{V_NN <= c0} subset Omega``: every box not inside Omega has ``V_NN > c0``.
3. ``grad V_NN . f < 0`` on ``{c0 <= V_NN <= c}``: every box is closed by one of
   ``D_hi < 0`` (``D = grad V_NN . f``), ``V_hi < c0``, or ``V_lo > c``.
4. On the boundary of ``R``, ``V_NN > c`` (boxes touching it have ``V_lo > c``), or, with
   ``inflow`` (single networks, the default), the flow points strictly into ``R``: a box
   touching a face of ``R`` may also close by condition 3 if the interval of ``f`` over the
   box has ``f_i > 0`` where it touches the lower face ``x_i = low_i`` and ``f_i < 0`` where it
   touches the upper one (a DOA that leaves the box, two_machine's, needs it: there
   ``V_NN <= c`` reaches the boundary).

Then ``S = {x in R : V_NN(x) <= c}`` is compact and forward invariant (the flow cannot cross
``V_NN = c`` upward, nor leave ``R`` without doing so: where ``S`` meets the boundary of
``R`` the flow enters ``R``); on ``S \\ {V_NN < c0}``
``V_NN`` decreases at a rate bounded away from 0, so every trajectory enters ``{V_NN < c0}``
within finite time, hence ``Omega``, and converges to the equilibrium.

Branch and bound: boxes are kept in a pool ordered by their lower bound ``V_lo``; the lowest are
split into four until closed, or stuck at ``min_width``. A stuck box caps ``c`` below its
``V_lo``; the search ends when no unresolved box lies below the cap. Boxes above the cap are
closed by ``V_lo > c``. A run that exceeds ``max_boxes`` or ``max_seconds`` first raises
:class:`CertificationError` with the level it had reached (not a certificate).

A classifier + regressor composite (``V_NN = 1`` where the classifier's ``p > theta``, else
``clip(r, 0, 1)``) is certified by :func:`certify_composite`: ``p > theta`` is proven on
``R \\ D`` for a box ``D`` (so ``{V_NN <= c} subset {x in D : r <= c}`` for ``c < 1``), then
the proof above runs for the regressor ``r`` on ``D`` instead of ``R``, with the affine-form
enclosure :meth:`TanhMLP.enclose_affine` (the interval form is too wide on 4 x 64 nets).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np

from zubov_exp.certify import interval as ia
from zubov_exp.certify.bounds import TanhMLP, lie_derivative, lie_derivative_affine, quarter
from zubov_exp.certify.fields import field_for
from zubov_exp.certify.interval import down, up


class CertificationError(RuntimeError):
    """A formal run that could not close its branch and bound: no certificate."""


@dataclass
class FormalCertificate:
    level: float
    c0: float
    certified_fraction_of_doa: float | None
    n_boxes: int
    n_closed: dict
    min_width: float
    seconds: float
    quadratic_region: dict
    recheck: dict = field(default_factory=dict)
    kind: str = "formal"
    domain: dict | None = None  # composite only: the box D the regressor's proof ran on
    boundary: str | None = None  # "inflow": condition 4 may close boundary boxes by inflow
    classifier: dict | None = None  # composite only: the proof that p > theta on R \ D
    #: systems without a limit cycle: how the DOA's area inside the box was measured
    #: (:func:`doa_area`), the denominator of ``certified_fraction_of_doa``
    doa_area: dict | None = None
    #: single networks: the enclosure that closed the boxes ("interval" or "affine")
    enclosure: str | None = None
    #: single networks: the box (lowest V_lo) left unresolved at min_width that caps the level
    level_capped_by: dict | None = None

    def to_dict(self) -> dict:
        out = asdict(self)
        for k in ("domain", "classifier", "doa_area", "boundary", "enclosure",
                  "level_capped_by"):  # vdp: the dictionary of before
            if out[k] is None:
                del out[k]
        return out


def _evaluate(net: TanhMLP, fld, region, lo, hi, c0, affine: bool = False,
              lie_affine: bool = False):
    """Bounds and the 'needs work' flag of each box (independent of the target level c).

    ``affine``: the affine-form enclosure (:meth:`TanhMLP.enclose_affine`), else the interval
    one (:meth:`TanhMLP.enclose`). ``lie_affine`` (with ``affine``, a field with
    ``jacobian_interval``): ``grad V_NN . f`` also by :func:`lie_derivative_affine`, the
    tighter of the two upper bounds kept (both are enclosures)."""
    if affine and lie_affine:
        (V_lo, V_hi), G, g = net.enclose_affine(lo, hi, forms=True)
    else:
        (V_lo, V_hi), G = (net.enclose_affine if affine else net.enclose)(lo, hi)
    D = lie_derivative(G, fld.interval(lo, hi))
    if affine and lie_affine:
        F_m = fld.interval(g.m, g.m)
        J = fld.jacobian_interval(ia.down(g.m - g.rad), ia.up(g.m + g.rad))
        Da = lie_derivative_affine(g, F_m, J)
        D = (np.maximum(D[0], Da[0]), np.minimum(D[1], Da[1]))
    in_omega = region.contains_boxes(lo, hi)
    bad_c0 = ~in_omega & (V_lo <= c0)
    decreasing = D[1] < 0
    excused = (V_hi < c0) & in_omega
    return V_lo, V_hi, D[1], bad_c0, ~(decreasing | excused) | bad_c0


def certify_formal(model, system, *, level: float | None = None, c0: float | None = None,
                   initial: int = 32, min_width: float | None = None,
                   max_boxes: int = 3_000_000,
                   max_seconds: float = 900.0, batch: int = 8192, area_grid: int = 1201,
                   recheck: bool = True, progress: bool = False, domain=None,
                   domain_margin: float = 0.02, domain_grid: int = 601,
                   classifier_min_width: float | None = None, doa_grid: int = 401,
                   doa_M: float | None = None, inflow: bool = True,
                   c0_fraction: float = 0.7, enclosure: str = "interval") -> FormalCertificate:
    """Prove ``{V_NN <= c} subset DOA`` by interval branch and bound; return the certificate.

    Parameters
    ----------
    model : ZubovModel or CompositeModel
        A single tanh network on the state (``load_model``), or a classifier + regressor
        composite of two such networks (the classifier with a sigmoid output); see
        :func:`certify_composite` for the composite's proof and the ``domain*`` arguments.
    system : System
        The system (``vdp``); its dimension must equal the model's.
    level : float, optional
        The level to prove. ``None``: the largest the branch and bound reaches at
        ``min_width``. A given level that is not reached raises :class:`CertificationError`.
    c0 : float, optional
        Inner level (``{V_NN <= c0}`` inside the quadratic region); default ``c0_fraction``
        times the minimum of ``V_NN`` on the region's boundary ellipse.
    c0_fraction : float
        In (0, 1); default 0.7. Nearer 1 puts ``c0`` above more of the network's error near the
        equilibrium (boxes inside the region with ``V_NN < c0`` need no decrease), at the cost
        of finer boxes along the region's boundary, where ``V_NN > c0`` must be proven.
    initial, min_width : int, float
        Initial grid of ``initial x initial`` boxes over the model's region; smallest side
        (default 2e-3 for a single network, 5e-4 for a composite, whose 4 x 64 regressor is
        steep near the limit cycle: at 2e-3 the level on the candidate vdp model stops at 0.770,
        at 5e-4 at 0.880).
    area_grid : int
        ``certified_fraction_of_doa`` from an ``area_grid``-squared grid (0: not computed): the
        area of ``{V_NN <= c}`` over the DOA's area inside the region box, which is the area
        inside the system's ``limit_cycle()`` where it has one (vdp), else :func:`doa_area`
        (Algorithm 1 labels on a ``doa_grid``-squared grid, stopping level ``doa_M``, default
        the model's own ``M``, else 200).
    recheck : bool
        Re-check every closing box in Arb (python-flint); a failure raises. With
        ``enclosure="affine"`` the re-check is recorded as skipped (as for a composite's
        regressor): the Arb re-check computes the natural interval form only.
    enclosure : str
        Single networks: ``"interval"`` (:meth:`TanhMLP.enclose`, the default, re-checked in
        Arb) or ``"affine"`` (:meth:`TanhMLP.enclose_affine`, the composite's, with
        ``grad V_NN . f`` by :func:`lie_derivative_affine` where the field has
        ``jacobian_interval``: much tighter on a 3 x 48 net near the DOA's boundary, so boxes
        close at coarser widths; float64 outward-rounded bounds only, no Arb re-check, and no
        libm in ``tanh``, ``sin``, ``cos``: :func:`interval.tanh_point`).
    inflow : bool
        Single networks: condition 4 of the module's proof also accepts, on the boundary of the
        region box, the flow pointing strictly into it (the composite's proof keeps
        ``r > c`` on the boundary of its box ``D``).
    max_boxes, max_seconds : int, float
        Budget; exceeded, the run raises :class:`CertificationError` saying how far it got.
    """
    dim = getattr(model, "dim", None)
    if doa_M is None:
        doa_M = getattr(getattr(model, "regressor", model), "M", None) or 200.0
    if dim != system.dim:
        raise ValueError(f"model dimension {dim} != system {system.name!r} dimension {system.dim}")
    if level is not None and not 0 < level < 1:
        raise ValueError(f"level must lie in (0, 1), got {level!r}")
    if min_width is None:
        min_width = 5e-4 if is_composite(model) else 2e-3
    if not min_width > 0:
        raise ValueError(f"min_width must be > 0, got {min_width!r}")
    if not 0 < c0_fraction < 1:
        raise ValueError(f"c0_fraction must lie in (0, 1), got {c0_fraction!r}")
    if enclosure not in ("interval", "affine"):
        raise ValueError(f"enclosure must be 'interval' or 'affine', got {enclosure!r}")
    if is_composite(model):
        if enclosure != "interval":
            raise ValueError("enclosure is for a single network; a composite's regressor always "
                             "uses the affine form")
        return certify_composite(
            model, system, level=level, c0=c0, initial=initial, min_width=min_width,
            max_boxes=max_boxes, max_seconds=max_seconds, batch=batch, area_grid=area_grid,
            recheck=recheck, progress=progress, domain=domain, domain_margin=domain_margin,
            domain_grid=domain_grid, classifier_min_width=classifier_min_width,
            doa_grid=doa_grid, doa_M=doa_M, c0_fraction=c0_fraction)
    if domain is not None:
        raise ValueError("domain is for a classifier + regressor composite; this model is a "
                         "single network (its proof runs on its region box)")
    t0 = time.perf_counter()
    net = TanhMLP.from_model(model)
    fld = field_for(system)
    region = fld.quadratic_region()
    R_lo, R_hi = np.asarray(model.region_low, float), np.asarray(model.region_high, float)
    if c0 is None:
        c0 = _default_c0(net, region, frac=c0_fraction)
    if not c0 > 0:
        raise CertificationError(f"V_NN is not positive on the quadratic region's boundary "
                                 f"(c0 = {c0:.4g}): no inner level to start from")
    affine = enclosure == "affine"
    c, counts, n_boxes, closed, capped_by = _lyapunov(
        net, fld, region, R_lo, R_hi, level=level, c0=c0, initial=initial, min_width=min_width,
        max_boxes=max_boxes, max_seconds=max_seconds, batch=batch, progress=progress, t0=t0,
        inflow=inflow, affine=affine, return_cap=True,
        lie_affine=affine and hasattr(fld, "jacobian_interval"))
    rec = {}
    if recheck and affine:
        rec = {"skipped": True, "reason": _NO_RECHECK_SINGLE,
               "n_closed_boxes": int(sum(len(b[0]) for b in closed))}
    elif recheck:
        from zubov_exp.certify.recheck import recheck_boxes

        rec = recheck_boxes(net, fld, region, closed, c0, c, R_lo, R_hi, inflow=inflow)
        if rec["n_failed"]:
            raise CertificationError(
                f"Arb re-check failed on {rec['n_failed']} of {rec['n_checked']} boxes: "
                "no certificate")
    doa = _doa_in_box(system, R_lo, R_hi, area_grid, doa_grid, doa_M)
    frac = _fraction_of_doa(net, system, c, R_lo, R_hi, area_grid, doa)
    return FormalCertificate(level=c, c0=float(c0), certified_fraction_of_doa=frac,
                             n_boxes=int(n_boxes), n_closed=counts, min_width=float(min_width),
                             seconds=time.perf_counter() - t0,
                             quadratic_region=region.proof, recheck=rec,
                             doa_area=None if doa is None else doa.get("measured"),
                             boundary="inflow" if inflow else None, enclosure=enclosure,
                             level_capped_by=capped_by)


def _grid_boxes(B_lo, B_hi, n0: int, n1: int):
    """An ``n0 x n1`` grid of boxes exactly covering ``[B_lo, B_hi]`` (outer edges exact)."""
    g0 = np.linspace(B_lo[0], B_hi[0], n0 + 1)
    g1 = np.linspace(B_lo[1], B_hi[1], n1 + 1)
    g0[0], g0[-1], g1[0], g1[-1] = B_lo[0], B_hi[0], B_lo[1], B_hi[1]
    a, b = np.meshgrid(np.arange(n0), np.arange(n1), indexing="ij")
    a, b = a.ravel(), b.ravel()
    return np.stack([g0[a], g1[b]], 1), np.stack([g0[a + 1], g1[b + 1]], 1)


def inflow_boxes(fld, lo, hi, R_lo, R_hi) -> np.ndarray:
    """Per box: whether the flow points strictly into ``[R_lo, R_hi]`` on every face of it
    that the box touches (the interval of ``f`` over the whole box: ``f_i > 0`` at a lower
    face ``x_i = R_lo_i``, ``f_i < 0`` at an upper one); True for a box touching none."""
    F_lo, F_hi = fld.interval(lo, hi)
    ok = np.where(np.isclose(lo, R_lo), F_lo > 0, True) & np.where(np.isclose(hi, R_hi),
                                                                   F_hi < 0, True)
    return ok.all(1)


def _initial_boxes(R_lo, R_hi, initial: int):
    """The branch and bound's first ``initial x initial`` boxes over ``[R_lo, R_hi]``."""
    if initial & (initial - 1):
        return _grid_boxes(R_lo, R_hi, initial, initial)
    # the grid of before, bit for bit; k / initial + 1 / initial is exact for a power of
    # two, so neighbouring boxes share their edge exactly
    g = np.linspace(0.0, 1.0, initial + 1)
    a, b = np.meshgrid(g[:-1], g[:-1], indexing="ij")
    span = R_hi - R_lo
    lo = np.stack([R_lo[0] + a.ravel() * span[0], R_lo[1] + b.ravel() * span[1]], 1)
    hi = np.stack([R_lo[0] + (a.ravel() + 1 / initial) * span[0],
                   R_lo[1] + (b.ravel() + 1 / initial) * span[1]], 1)
    hi[np.isclose(hi, R_hi)] = np.broadcast_to(R_hi, hi.shape)[np.isclose(hi, R_hi)]
    return lo, hi


def _level_reached(cap, stuck_lo, *, level, c0, min_width, name, n_boxes) -> float:
    """The proven level ``c`` (rounded down) once no open box lies below it; raises
    :class:`CertificationError` where it misses a given ``level`` or is not above ``c0``."""
    c = float(down(np.array(min(cap, stuck_lo))))
    if level is not None and c < level:
        raise CertificationError(
            f"could not prove level {level:g}: boxes of width {min_width:g} where grad {name} . f "
            f"< 0 is not proven have {name} down to {stuck_lo:.4g} ({n_boxes} boxes)")
    if c <= c0:
        raise CertificationError(
            f"the level reached ({c:.4g}) is not above the inner level c0 = {c0:.4g}: "
            f"grad {name} . f < 0 is not proven near {{{name} = c0}} ({n_boxes} boxes)")
    return c


def _lyapunov(net: TanhMLP, fld, region, R_lo, R_hi, *, level, c0, initial, min_width,
              max_boxes, max_seconds, batch, progress, t0, name: str = "V_NN",
              affine: bool = False, return_cap: bool = False, inflow: bool = False,
              lie_affine: bool = False):
    """Conditions 2-4 of the module's proof for ``net`` on the box ``[R_lo, R_hi]``
    (``inflow``: condition 4 also by the flow entering the box, see :func:`inflow_boxes`).

    Returns ``(c, counts, n_boxes, closed)``: the level reached, the closing reasons, the boxes
    evaluated and the closed boxes (for the Arb re-check). Raises :class:`CertificationError`.
    """
    lo, hi = _initial_boxes(R_lo, R_hi, initial)
    cap = 1.0 if level is None else float(level)  # levels at or above cap are not sought
    stuck_lo = np.inf  # min V_lo over stuck boxes: c must stay below it
    capped_by = None  # the stuck box with that V_lo
    counts = {"decreasing": 0, "inner": 0, "above_level": 0, "stuck_above_level": 0}
    if inflow:
        counts["boundary_inflow"] = 0  # of the decreasing / inner ones: touching R, flow enters
    n_boxes = 0
    closed = []  # (lo, hi, reason) of every closed box, for the re-check
    pool = {k: np.zeros((0, 2)) for k in ("lo", "hi")}
    pool["V_lo"] = np.zeros(0)
    new_lo, new_hi = lo, hi
    while True:
        if len(new_lo):
            n_boxes += len(new_lo)
            V_lo, V_hi, D_hi, bad_c0, work = _evaluate(net, fld, region, new_lo, new_hi, c0,
                                                       affine, lie_affine)
            touches = np.any(np.isclose(new_lo, R_lo) | np.isclose(new_hi, R_hi), axis=1)
            if inflow:
                enters = np.ones(len(new_lo), bool)
                enters[touches] = inflow_boxes(fld, new_lo[touches], new_hi[touches], R_lo, R_hi)
                work = work | (touches & ~enters)
                counts["boundary_inflow"] += int((touches & enters & ~work).sum())
            else:
                work = work | touches
            done = ~work
            counts["decreasing"] += int((done & (D_hi < 0)).sum())
            counts["inner"] += int((done & ~(D_hi < 0)).sum())
            closed.append((new_lo[done], new_hi[done], (D_hi < 0)[done]))
            width = (new_hi - new_lo).max(1)
            small = work & (width <= min_width)
            if (small & bad_c0).any():
                raise CertificationError(
                    f"could not prove {{{name} <= c0}} inside the quadratic region (c0 = {c0:.4g}): "
                    f"a box of width {min_width:g} outside it has {name} <= c0 ({n_boxes} boxes)")
            if small.any():
                j = int(np.nonzero(small)[0][np.argmin(V_lo[small])])
                if V_lo[j] < stuck_lo:
                    capped_by = {"V_lo": float(V_lo[j]), "box_low": new_lo[j].tolist(),
                                 "box_high": new_hi[j].tolist(), "D_hi": float(D_hi[j]),
                                 "touches_boundary": bool(touches[j])}
                stuck_lo = min(stuck_lo, float(V_lo[small].min()))
                counts["stuck_above_level"] += int(small.sum())
                closed.append((new_lo[small], new_hi[small], np.zeros(int(small.sum()), bool)))
            keep = work & ~small
            pool = {"lo": np.concatenate([pool["lo"], new_lo[keep]]),
                    "hi": np.concatenate([pool["hi"], new_hi[keep]]),
                    "V_lo": np.concatenate([pool["V_lo"], V_lo[keep]])}
        limit = min(cap, stuck_lo)
        below = np.nonzero(pool["V_lo"] <= limit)[0]
        if below.size == 0:
            break
        if n_boxes > max_boxes or time.perf_counter() - t0 > max_seconds:
            reached = min(limit, float(pool["V_lo"].min()))
            raise CertificationError(
                f"branch and bound did not close within its budget ({n_boxes} boxes, "
                f"{time.perf_counter() - t0:.0f} s): levels below {reached:.4g} were settled, "
                f"{below.size} boxes below {limit:.4g} still open; no certificate")
        take = below[np.argsort(pool["V_lo"][below])[:batch]]
        V_lo_taken = pool["V_lo"][take[0]]
        lo, hi = pool["lo"][take], pool["hi"][take]
        rest = np.ones(len(pool["V_lo"]), bool)
        rest[take] = False
        pool = {k: v[rest] for k, v in pool.items()}
        new_lo, new_hi = quarter(lo, hi)
        if progress:
            print(f"boxes {n_boxes}, pool {len(pool['V_lo'])}, cap {limit:.5f}, settled below "
                  f"{min(float(np.min(pool['V_lo'], initial=limit)), float(V_lo_taken)):.5f}",
                  flush=True)

    c = _level_reached(cap, stuck_lo, level=level, c0=c0, min_width=min_width, name=name,
                       n_boxes=n_boxes)
    counts["above_level"] = int(len(pool["V_lo"]))
    closed.append((pool["lo"], pool["hi"], np.zeros(len(pool["V_lo"]), bool)))
    if return_cap:
        return c, counts, n_boxes, closed, capped_by
    return c, counts, n_boxes, closed


def _default_c0(net: TanhMLP, region, n: int = 4000, frac: float = 0.7) -> float:
    """``frac`` times the smallest ``V_NN`` on the boundary ellipse of the quadratic region."""
    w, U = np.linalg.eigh(region.P)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = (np.stack([np.cos(t), np.sin(t)], 1) * np.sqrt(region.r / w)) @ U.T
    if region.center is not None:
        pts = pts + region.center_point
    return frac * float(net.value(pts).min())


def _cell_centres(low, high, n: int):
    """The ``n x n`` cell centres of the box ``[low, high]`` as ``(n * n, 2)`` points, and the
    area of one cell: the grid on which every area here (certified set, DOA) is counted."""
    gx = low[0] + (np.arange(n) + 0.5) * (high[0] - low[0]) / n
    gy = low[1] + (np.arange(n) + 0.5) * (high[1] - low[1]) / n
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    return np.stack([X.ravel(), Y.ravel()], 1), (high[0] - low[0]) * (high[1] - low[1]) / n ** 2


def _shoelace(curve: np.ndarray) -> float:
    """Area inside a closed polygon given as an ``(n, 2)`` array (last != first)."""
    return float(0.5 * abs(np.dot(curve[:, 0], np.roll(curve[:, 1], -1))
                           - np.dot(curve[:, 1], np.roll(curve[:, 0], -1))))


def doa_area(system, low, high, n: int = 401, *, M: float = 200.0, alpha: float | None = None,
             coarse: bool = True, solver: str = "auto") -> dict:
    """The area of the DOA's part inside the box ``[low, high]`` of a 2-D system, measured by
    Algorithm 1 labels on a grid; for any system, without knowing its DOA's boundary.

    Each of the ``n x n`` cell centres of the box is labelled by
    :func:`zubov_exp.solvers.zubov_values` (stopping level ``M``, the default engine): stable
    where its trajectory converged (``V < 1``). The area is the stable fraction times the box's
    area. Its error comes from the cells the DOA's boundary crosses: ``boundary_cells`` counts
    the cells with a 4-neighbour of the other label, and ``boundary_bound`` = half their area
    bounds the error when each such cell is at worst half mislabelled (a boundary that is
    smooth on the cell's scale); it is the stated ``error``. ``coarse``: the area on the
    ``(n // 2) x (n // 2)`` grid too; ``coarse_difference``, the two areas' difference, is the
    error actually seen (far below the bound: the cells' errors have both signs and cancel).

    ``M`` must lie in the gap of the system's I values on the box (Algorithm 1's rule): then a
    stable sample converges with ``I < M`` and an unstable one reaches ``M``. Returns a dict
    (``area``, ``stable_fraction``, ``box_area``, ``n``, ``boundary_cells``,
    ``boundary_bound``, ``error``, ``seconds``, ``method``, and with ``coarse``
    ``area_coarse``, ``coarse_difference``).
    """
    from zubov_exp.solvers import zubov_values

    low, high = np.asarray(low, float).reshape(-1), np.asarray(high, float).reshape(-1)
    if low.shape != (2,) or high.shape != (2,) or not np.all(low < high):
        raise ValueError(f"doa_area needs a 2-D box with low < high, got low={low.tolist()} "
                         f"high={high.tolist()}")
    if int(n) != n or n < 4:
        raise ValueError(f"doa_area: n (cells per side) must be an integer >= 4, got {n!r}")
    if getattr(system, "dim", None) != 2:
        raise ValueError(f"doa_area measures 2-D systems; {getattr(system, 'name', system)!r} "
                         f"has dimension {getattr(system, 'dim', None)}")
    box_area = float(np.prod(high - low))

    def one(k: int) -> tuple[float, int, float, float]:
        t = time.perf_counter()
        res = zubov_values(system, _cell_centres(low, high, k)[0], M=M, alpha=alpha,
                           solver=solver)
        st = (np.asarray(res.V) < 1).reshape(k, k)
        edge = np.zeros_like(st)
        dx, dy = st[1:] != st[:-1], st[:, 1:] != st[:, :-1]
        edge[1:] |= dx
        edge[:-1] |= dx
        edge[:, 1:] |= dy
        edge[:, :-1] |= dy
        return float(st.mean()), int(edge.sum()), box_area / k ** 2, time.perf_counter() - t

    frac, n_edge, cell, secs = one(int(n))
    out = {"method": f"Algorithm 1 labels (zubov_values, M = {M:g}) on the {int(n)} x {int(n)} "
                     "cell centres of the box; area = stable fraction x box area",
           "area": frac * box_area, "stable_fraction": frac, "box_area": box_area, "n": int(n),
           "M": float(M), "boundary_cells": n_edge, "boundary_bound": 0.5 * n_edge * cell,
           "error": 0.5 * n_edge * cell, "seconds": secs}
    if coarse:
        frac_c, n_edge_c, cell_c, secs_c = one(int(n) // 2)
        out.update(n_coarse=int(n) // 2, area_coarse=frac_c * box_area,
                   coarse_difference=abs(frac - frac_c) * box_area,
                   boundary_bound_coarse=0.5 * n_edge_c * cell_c, seconds_coarse=secs_c)
    return out


def _doa_in_box(system, R_lo, R_hi, area_grid, doa_grid, doa_M) -> dict | None:
    """The denominator of ``certified_fraction_of_doa``: ``{"area": ...}`` from the limit
    cycle (shoelace; vdp, whose DOA lies inside the box), else ``{"area", "measured"}`` from
    :func:`doa_area`; ``None`` when no fraction is asked (``area_grid`` 0)."""
    if not area_grid:
        return None
    if hasattr(system, "limit_cycle"):
        return {"area": _shoelace(system.limit_cycle())}
    if system.dim != 2 or not doa_grid:
        return None
    measured = doa_area(system, R_lo, R_hi, doa_grid, M=doa_M)
    return {"area": measured["area"], "measured": measured}


def _fraction_of_doa(net: TanhMLP, system, c, R_lo, R_hi, n, doa) -> float | None:
    """Area of ``{V_NN <= c}`` (grid count) over the DOA's area inside the box (``doa``, from
    :func:`_doa_in_box`: inside the limit cycle, or measured by :func:`doa_area`)."""
    if doa is None or not n:
        return None
    pts, cell = _cell_centres(R_lo, R_hi, n)
    return float((net.value(pts) <= c).sum() * cell / doa["area"])


# ---- classifier + regressor composites ------------------------------------------------------

def is_composite(model) -> bool:
    """Whether ``model`` is a classifier + regressor composite (``CompositeModel``)."""
    return all(hasattr(model, a) for a in ("classifier", "regressor", "theta"))


def logit_upper(theta: float) -> float:
    """A float64 ``L >= logit(theta) = log(theta / (1 - theta))`` (Arb, then one step up), so
    that a logit ``z > L`` proves ``sigmoid(z) > theta`` (sigmoid is increasing)."""
    import flint

    t = flint.arb(float(theta))
    L = (t.log() - (1 - t).log()).upper()
    return float(up(np.array(float(L))))


def certify_composite(model, system, *, level=None, c0=None, initial=32, min_width=5e-4,
                      max_boxes=3_000_000, max_seconds=900.0, batch=8192, area_grid=1201,
                      recheck=True, progress=False, domain=None, domain_margin=0.02,
                      domain_grid=601, classifier_min_width=None, doa_grid=401,
                      doa_M=200.0, c0_fraction=0.7) -> FormalCertificate:
    """Formal certificate of a composite ``V_NN = 1 if p > theta else clip(r, 0, 1)``.

    The proof (``R`` the regressor's region box, ``D = [D_lo, D_hi]`` a box inside ``R``):

    A. The classifier says unstable on ``R \\ D``: on every box of a cover of the closed frame
       ``cl(R \\ D)``, the enclosure of the classifier's pre-sigmoid output (its logit) has a
       lower end above ``L >= logit(theta)``, so ``p > theta`` there, hence ``V_NN = 1``.
    B. Conditions 1-4 of the module's proof for the regressor ``r`` on ``D`` instead of ``R``
       (the boundary condition 4 is ``r > c`` on the boundary of ``D``), at a level ``c < 1``.

    For ``c < 1``, ``V_NN(x) <= c`` iff ``p(x) <= theta`` and ``r(x) <= c``; by A such ``x``
    in ``R`` lie in ``D``, so ``{x in R : V_NN <= c} subset S_D = {x in D : r(x) <= c}``, and by
    B ``S_D`` is compact, forward invariant and in the DOA (the argument of the module's
    docstring with ``D`` for ``R``). The classifier's errors inside ``D`` only shrink the
    composite's set below ``S_D``; they cannot make it unsound.

    ``domain``: ``D`` as ``(low, high)`` (each ``(2,)``), or ``None``: the smallest box around the
    points of a ``domain_grid``-squared grid of ``R`` where ``p <= theta``, widened by
    ``domain_margin`` times ``R``'s side on each side and clipped to ``R``.
    ``classifier_min_width``: smallest box side for part A (default ``min_width``); a box of
    that width where ``p > theta`` is not proven raises :class:`CertificationError`.

    ``n_boxes`` / ``n_closed`` / ``c0`` / ``level`` are those of the regressor's proof (B),
    ``classifier`` holds part A's, ``domain`` the box ``D``; ``certified_fraction_of_doa`` is
    the area of the composite's ``{V_NN <= c}`` over the DOA's area inside the box.
    """
    t0 = time.perf_counter()
    reg = model.regressor
    net = TanhMLP.from_model(reg)
    cls_net = TanhMLP.logits_of(model.classifier)
    fld = field_for(system)
    region = fld.quadratic_region()
    R_lo, R_hi = np.asarray(reg.region_low, float), np.asarray(reg.region_high, float)
    theta = float(model.theta)
    L = logit_upper(theta)
    cmw = min_width if classifier_min_width is None else float(classifier_min_width)
    if not cmw > 0:
        raise ValueError(f"classifier_min_width must be > 0, got {cmw!r}")
    D_lo, D_hi, dom = _choose_domain(cls_net, L, R_lo, R_hi, domain, domain_margin, domain_grid)

    # A. p > theta on R \ D
    cls = _classifier_unstable(cls_net, L, R_lo, R_hi, D_lo, D_hi, initial=initial,
                               min_width=cmw, max_boxes=max_boxes, max_seconds=max_seconds,
                               batch=batch, t0=t0, progress=progress)
    # B. the Lyapunov proof for r on D
    if c0 is None:
        c0 = _default_c0(net, region, frac=c0_fraction)
    if not c0 > 0:
        raise CertificationError(f"the regressor r is not positive on the quadratic region's "
                                 f"boundary (c0 = {c0:.4g}): no inner level to start from "
                                 f"(classifier part proven on {cls['n_boxes']} boxes)")
    try:
        c, counts, n_boxes, closed, capped_by = _lyapunov(
            net, fld, region, D_lo, D_hi, level=level, c0=c0, initial=initial,
            min_width=min_width, max_boxes=max_boxes, max_seconds=max_seconds, batch=batch,
            progress=progress, t0=t0, name="r", affine=True, return_cap=True)
    except CertificationError as err:
        raise CertificationError(
            f"composite: the classifier part closed (p > theta on R \\ D, {cls['n_boxes']} "
            f"boxes, D = {_fmt_box(D_lo, D_hi)}), the regressor's proof on D did not: {err}"
        ) from None
    rec, cls_rec = {}, {}
    if recheck:
        from zubov_exp.certify.recheck import recheck_logit_boxes

        cls_rec = recheck_logit_boxes(cls_net, cls.pop("closed"), L)
        if cls_rec["n_failed"]:
            raise CertificationError(
                f"Arb re-check of the classifier part failed on {cls_rec['n_failed']} of "
                f"{cls_rec['n_checked']} boxes: no certificate")
        rec = {"skipped": True, "reason": _NO_RECHECK, "n_closed_boxes": int(
            sum(len(b[0]) for b in closed))}
    cls.pop("closed", None)
    cls = {"theta": theta, **cls, "recheck": cls_rec}
    doa = _doa_in_box(system, R_lo, R_hi, area_grid, doa_grid, doa_M)
    frac, frac_D = _composite_fraction(model, net, system, c, R_lo, R_hi, D_lo, D_hi, area_grid,
                                       doa)
    dom["fraction_of_doa_regressor_set"] = frac_D
    # what stops c from going higher: the smallest box (lowest r) left unresolved at
    # min_width; touches_boundary: r > c on the boundary of D not proven, else grad r . f < 0
    dom["level_capped_by"] = capped_by
    return FormalCertificate(level=c, c0=float(c0), certified_fraction_of_doa=frac,
                             n_boxes=int(n_boxes), n_closed=counts, min_width=float(min_width),
                             seconds=time.perf_counter() - t0,
                             quadratic_region=region.proof, recheck=rec, domain=dom,
                             classifier=cls,
                             doa_area=None if doa is None else doa.get("measured"))


#: what a proof closed by the float64 bounds alone rests on (no libm in tanh, sin, cos)
_FLOAT_BASIS = (
    "the float64 outward-rounded bounds (IEEE 754 basic operations, Higham's a priori bounds "
    "for the matrix products; tanh, sin and cos enclosed without libm: interval.tanh_point, "
    "interval.sin_cos_point)")

_NO_RECHECK = (
    "the regressor's boxes are closed with the affine-form enclosure (TanhMLP.enclose_affine), "
    "which the Arb re-check (natural interval form, ~14 ms a box on a 4 x 64 net in "
    "python-flint) does not reproduce; the regressor part rests on " + _FLOAT_BASIS)


_NO_RECHECK_SINGLE = (
    "the boxes are closed with the affine-form enclosures (TanhMLP.enclose_affine, and "
    "grad V_NN . f by bounds.lie_derivative_affine where the field has a Jacobian), which the "
    "Arb re-check (natural interval form) does not reproduce; the proof rests on "
    + _FLOAT_BASIS + "; the quadratic region's inequalities are checked in Arb")


def _fmt_box(lo, hi) -> str:
    return "[" + ", ".join(f"{a:.4g}..{b:.4g}" for a, b in zip(lo, hi)) + "]"


def _choose_domain(cls_net, L, R_lo, R_hi, domain, margin, n):
    """``D_lo, D_hi`` and the certificate's description of ``D`` (see :func:`certify_composite`)."""
    if domain is not None:
        D_lo, D_hi = (np.asarray(v, float).reshape(-1) for v in domain)
        if D_lo.shape != R_lo.shape or D_hi.shape != R_hi.shape:
            raise ValueError(f"domain needs (low, high) with {R_lo.size} entries each")
        if not (np.all(R_lo <= D_lo) and np.all(D_lo < D_hi) and np.all(D_hi <= R_hi)):
            raise ValueError(f"domain {_fmt_box(D_lo, D_hi)} must be a box inside the region "
                             f"{_fmt_box(R_lo, R_hi)} with low < high")
        return D_lo, D_hi, {"low": D_lo.tolist(), "high": D_hi.tolist(), "source": "given"}
    if not margin >= 0:
        raise ValueError(f"domain_margin must be >= 0, got {margin!r}")
    g0, g1 = np.linspace(R_lo[0], R_hi[0], n), np.linspace(R_lo[1], R_hi[1], n)
    X, Y = np.meshgrid(g0, g1, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel()], 1)
    stable = cls_net.value(pts) <= L  # p <= theta (up to the float evaluation)
    if not stable.any():
        raise CertificationError(f"the classifier scores p > theta on all of a {n} x {n} grid "
                                 "of the region: {V_NN <= c} is (nearly) empty, nothing to prove")
    s_lo, s_hi = pts[stable].min(0), pts[stable].max(0)
    w = margin * (R_hi - R_lo) + (R_hi - R_lo) / max(n - 1, 1)  # one grid step at least
    D_lo, D_hi = np.maximum(s_lo - w, R_lo), np.minimum(s_hi + w, R_hi)
    return D_lo, D_hi, {"low": D_lo.tolist(), "high": D_hi.tolist(), "source": "auto",
                        "margin": float(margin), "grid": int(n),
                        "stable_grid_low": s_lo.tolist(), "stable_grid_high": s_hi.tolist()}


def _frame(R_lo, R_hi, D_lo, D_hi):
    """Up to four closed boxes whose union is the closure of ``R \\ D``."""
    out = []
    if D_lo[0] > R_lo[0]:
        out.append(([R_lo[0], R_lo[1]], [D_lo[0], R_hi[1]]))
    if D_hi[0] < R_hi[0]:
        out.append(([D_hi[0], R_lo[1]], [R_hi[0], R_hi[1]]))
    if D_lo[1] > R_lo[1]:
        out.append(([D_lo[0], R_lo[1]], [D_hi[0], D_lo[1]]))
    if D_hi[1] < R_hi[1]:
        out.append(([D_lo[0], D_hi[1]], [D_hi[0], R_hi[1]]))
    return [(np.array(a, float), np.array(b, float)) for a, b in out]


def _classifier_unstable(cls_net, L, R_lo, R_hi, D_lo, D_hi, *, initial, min_width, max_boxes,
                         max_seconds, batch, t0, progress) -> dict:
    """Part A: the logit's lower bound is above ``L`` on a cover of ``cl(R \\ D)``."""
    ts = time.perf_counter()
    step = (R_hi - R_lo) / initial
    los, his = [np.zeros((0, 2))], [np.zeros((0, 2))]
    for a, b in _frame(R_lo, R_hi, D_lo, D_hi):
        n = np.maximum(np.ceil((b - a) / step).astype(int), 1)
        lo, hi = _grid_boxes(a, b, int(n[0]), int(n[1]))
        los.append(lo)
        his.append(hi)
    todo_lo, todo_hi = np.concatenate(los), np.concatenate(his)
    n_initial = len(todo_lo)
    n_boxes, n_split, margin = 0, 0, np.inf
    closed_lo, closed_hi = [], []
    while len(todo_lo):
        if n_boxes > max_boxes or time.perf_counter() - t0 > max_seconds:
            raise CertificationError(
                f"the classifier part (p > theta on R \\ D, D = {_fmt_box(D_lo, D_hi)}) did not "
                f"close within the budget: {n_boxes} boxes closed or split, {len(todo_lo)} open")
        lo, hi = todo_lo[:batch], todo_hi[:batch]
        todo_lo, todo_hi = todo_lo[batch:], todo_hi[batch:]
        (z_lo, _), _ = cls_net.enclose(lo, hi)  # the Arb re-check's enclosures
        n_boxes += len(lo)
        ok = z_lo > L
        if ok.any():
            margin = min(margin, float((z_lo[ok] - L).min()))
            closed_lo.append(lo[ok])
            closed_hi.append(hi[ok])
        bad = ~ok
        if bad.any():
            width = (hi - lo).max(1)
            stuck = bad & (width <= min_width)
            if stuck.any():
                j = int(np.nonzero(stuck)[0][0])
                raise CertificationError(
                    f"could not prove that the classifier says unstable (p > theta) on R \\ D, "
                    f"D = {_fmt_box(D_lo, D_hi)}: on the box {_fmt_box(lo[j], hi[j])} (width "
                    f"{min_width:g}) its logit is down to {z_lo[j]:.4g} <= logit(theta) = "
                    f"{L:.4g} ({n_boxes} classifier boxes); pass a larger domain")
            q_lo, q_hi = quarter(lo[bad], hi[bad])
            n_split += int(bad.sum())
            todo_lo, todo_hi = np.concatenate([todo_lo, q_lo]), np.concatenate([todo_hi, q_hi])
        if progress:
            print(f"classifier boxes {n_boxes}, open {len(todo_lo)}", flush=True)
    closed_lo = np.concatenate(closed_lo) if closed_lo else np.zeros((0, 2))
    closed_hi = np.concatenate(closed_hi) if closed_hi else np.zeros((0, 2))
    return {"logit_threshold_upper": float(L), "n_boxes": int(n_boxes),
            "n_initial": int(n_initial), "n_split": int(n_split), "n_closed": int(len(closed_lo)),
            "min_width": float(min_width),
            "min_logit_margin": None if not np.isfinite(margin) else float(margin),
            "seconds": time.perf_counter() - ts, "closed": (closed_lo, closed_hi)}


def _composite_fraction(model, net, system, c, R_lo, R_hi, D_lo, D_hi, n, doa):
    """Areas over the DOA's area inside the box (``doa``, from :func:`_doa_in_box`): the
    composite's ``{V_NN <= c}`` (the model's own evaluation) and the regressor's proven set
    ``{x in D : r <= c}``."""
    if doa is None or not n:
        return None, None
    area_lc = doa["area"]
    pts, cell = _cell_centres(R_lo, R_hi, n)
    V = model(pts)
    in_D = np.all((pts >= D_lo) & (pts <= D_hi), axis=1)
    r = net.value(pts)
    return (float((V <= c).sum() * cell / area_lc),
            float((in_D & (r <= c)).sum() * cell / area_lc))
