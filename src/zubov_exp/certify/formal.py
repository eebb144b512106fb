"""Formal certificate (2-D): ``{V_NN <= c}`` lies in the domain of attraction.

The proof (a Lyapunov argument; ``R`` the model's region box):

1. ``Omega = {x'Px <= r}`` is in the DOA: a quadratic Lyapunov function of the linearisation
   decreases on it, with the nonlinear remainder bounded rigorously (:mod:`.fields`).
2. ``{V_NN <= c0} subset Omega``: every box not inside Omega has ``V_NN > c0``.
3. ``grad V_NN . f < 0`` on ``{c0 <= V_NN <= c}``: every box is closed by one of
   ``D_hi < 0`` (``D = grad V_NN . f``), ``V_hi < c0``, or ``V_lo > c``.
4. ``V_NN > c`` on the boundary of ``R`` (boxes touching it have ``V_lo > c``).

Then ``S = {x in R : V_NN(x) <= c}`` is compact and forward invariant (the flow cannot cross
``V_NN = c`` upward, nor leave ``R`` without doing so); on ``S \\ {V_NN < c0}``
``V_NN`` decreases at a rate bounded away from 0, so every trajectory enters ``{V_NN < c0}``
within finite time, hence ``Omega``, and converges to the equilibrium.

Branch and bound: boxes are kept in a pool ordered by their lower bound ``V_lo``; the lowest are
split into four until closed, or stuck at ``min_width``. A stuck box caps ``c`` below its
``V_lo``; the search ends when no unresolved box lies below the cap. Boxes above the cap are
closed by ``V_lo > c``. A run that exceeds ``max_boxes`` or ``max_seconds`` first raises
:class:`CertificationError` with the level it had reached (not a certificate).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np

from zubov_exp.certify.bounds import TanhMLP, lie_derivative, quarter
from zubov_exp.certify.fields import field_for
from zubov_exp.certify.interval import down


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

    def to_dict(self) -> dict:
        return asdict(self)


def _evaluate(net: TanhMLP, fld, region, lo, hi, c0):
    """Bounds and the 'needs work' flag of each box (independent of the target level c)."""
    (V_lo, V_hi), G = net.enclose(lo, hi)
    D = lie_derivative(G, fld.interval(lo, hi))
    in_omega = region.contains_boxes(lo, hi)
    bad_c0 = ~in_omega & (V_lo <= c0)
    decreasing = D[1] < 0
    excused = (V_hi < c0) & in_omega
    return V_lo, V_hi, D[1], bad_c0, ~(decreasing | excused) | bad_c0


def certify_formal(model, system, *, level: float | None = None, c0: float | None = None,
                   initial: int = 32, min_width: float = 2e-3, max_boxes: int = 3_000_000,
                   max_seconds: float = 900.0, batch: int = 8192, area_grid: int = 1201,
                   recheck: bool = True, progress: bool = False) -> FormalCertificate:
    """Prove ``{V_NN <= c} subset DOA`` by interval branch and bound; return the certificate.

    Parameters
    ----------
    model : ZubovModel
        A single tanh network on the state (``load_model``).
    system : System
        The system (``vdp``); its dimension must equal the model's.
    level : float, optional
        The level to prove. ``None``: the largest the branch and bound reaches at
        ``min_width``. A given level that is not reached raises :class:`CertificationError`.
    c0 : float, optional
        Inner level (``{V_NN <= c0}`` inside the quadratic region); default 0.7 times the
        minimum of ``V_NN`` on the region's boundary ellipse.
    initial, min_width : int, float
        Initial grid of ``initial x initial`` boxes over the model's region; smallest side.
    area_grid : int
        ``certified_fraction_of_doa`` from an ``area_grid``-squared grid (0: not computed).
    recheck : bool
        Re-check every closing box in Arb (python-flint); a failure raises.
    max_boxes, max_seconds : int, float
        Budget; exceeded, the run raises :class:`CertificationError` saying how far it got.
    """
    dim = getattr(model, "dim", None)
    if dim != system.dim:
        raise ValueError(f"model dimension {dim} != system {system.name!r} dimension {system.dim}")
    if level is not None and not 0 < level < 1:
        raise ValueError(f"level must lie in (0, 1), got {level!r}")
    if not min_width > 0:
        raise ValueError(f"min_width must be > 0, got {min_width!r}")
    t0 = time.perf_counter()
    net = TanhMLP.from_model(model)
    fld = field_for(system)
    region = fld.quadratic_region()
    R_lo, R_hi = np.asarray(model.region_low, float), np.asarray(model.region_high, float)
    if c0 is None:
        c0 = _default_c0(net, region)
    if not c0 > 0:
        raise CertificationError(f"V_NN is not positive on the quadratic region's boundary "
                                 f"(c0 = {c0:.4g}): no inner level to start from")

    g = np.linspace(0.0, 1.0, initial + 1)
    a, b = np.meshgrid(g[:-1], g[:-1], indexing="ij")
    span = R_hi - R_lo
    lo = np.stack([R_lo[0] + a.ravel() * span[0], R_lo[1] + b.ravel() * span[1]], 1)
    hi = np.stack([R_lo[0] + (a.ravel() + 1 / initial) * span[0],
                   R_lo[1] + (b.ravel() + 1 / initial) * span[1]], 1)
    hi[np.isclose(hi, R_hi)] = np.broadcast_to(R_hi, hi.shape)[np.isclose(hi, R_hi)]

    cap = 1.0 if level is None else float(level)  # levels at or above cap are not sought
    stuck_lo = np.inf  # min V_lo over stuck boxes: c must stay below it
    counts = {"decreasing": 0, "inner": 0, "above_level": 0, "stuck_above_level": 0}
    n_boxes = 0
    closed = []  # (lo, hi, reason) of every closed box, for the re-check
    pool = {k: np.zeros((0, 2)) for k in ("lo", "hi")}
    pool["V_lo"] = np.zeros(0)
    new_lo, new_hi = lo, hi
    while True:
        if len(new_lo):
            n_boxes += len(new_lo)
            V_lo, V_hi, D_hi, bad_c0, work = _evaluate(net, fld, region, new_lo, new_hi, c0)
            touches = np.any(np.isclose(new_lo, R_lo) | np.isclose(new_hi, R_hi), axis=1)
            work = work | touches
            done = ~work
            counts["decreasing"] += int((done & (D_hi < 0)).sum())
            counts["inner"] += int((done & ~(D_hi < 0)).sum())
            closed.append((new_lo[done], new_hi[done], (D_hi < 0)[done]))
            width = (new_hi - new_lo).max(1)
            small = work & (width <= min_width)
            if (small & bad_c0).any():
                raise CertificationError(
                    f"could not prove {{V_NN <= c0}} inside the quadratic region (c0 = {c0:.4g}): "
                    f"a box of width {min_width:g} outside it has V_NN <= c0 ({n_boxes} boxes)")
            if small.any():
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
        lo, hi = pool["lo"][take], pool["hi"][take]
        rest = np.ones(len(pool["V_lo"]), bool)
        rest[take] = False
        pool = {k: v[rest] for k, v in pool.items()}
        new_lo, new_hi = quarter(lo, hi)
        if progress:
            print(f"boxes {n_boxes}, pool {len(pool['V_lo'])}, cap {limit:.5f}", flush=True)

    c = float(down(np.array(min(cap, stuck_lo))))
    if level is not None and c < level:
        raise CertificationError(
            f"could not prove level {level:g}: boxes of width {min_width:g} where grad V_NN . f "
            f"< 0 is not proven have V_NN down to {stuck_lo:.4g} ({n_boxes} boxes)")
    if c <= c0:
        raise CertificationError(
            f"the level reached ({c:.4g}) is not above the inner level c0 = {c0:.4g}: "
            f"grad V_NN . f < 0 is not proven near {{V_NN = c0}} ({n_boxes} boxes)")
    counts["above_level"] = int(len(pool["V_lo"]))
    closed.append((pool["lo"], pool["hi"], np.zeros(len(pool["V_lo"]), bool)))
    rec = {}
    if recheck:
        from zubov_exp.certify.recheck import recheck_boxes

        rec = recheck_boxes(net, fld, region, closed, c0, c, R_lo, R_hi)
        if rec["n_failed"]:
            raise CertificationError(
                f"Arb re-check failed on {rec['n_failed']} of {rec['n_checked']} boxes: "
                "no certificate")
    frac = _fraction_of_doa(net, system, c, R_lo, R_hi, area_grid)
    return FormalCertificate(level=c, c0=float(c0), certified_fraction_of_doa=frac,
                             n_boxes=int(n_boxes), n_closed=counts, min_width=float(min_width),
                             seconds=time.perf_counter() - t0,
                             quadratic_region=region.proof, recheck=rec)


def _default_c0(net: TanhMLP, region, n: int = 4000, frac: float = 0.7) -> float:
    """``frac`` times the smallest ``V_NN`` on the boundary ellipse of the quadratic region."""
    w, U = np.linalg.eigh(region.P)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    pts = (np.stack([np.cos(t), np.sin(t)], 1) * np.sqrt(region.r / w)) @ U.T
    return frac * float(net.value(pts).min())


def _fraction_of_doa(net: TanhMLP, system, c, R_lo, R_hi, n) -> float | None:
    """Area of ``{V_NN <= c}`` (grid count) over the area inside the limit cycle (shoelace)."""
    if not hasattr(system, "limit_cycle") or not n:
        return None
    lc = system.limit_cycle()
    area_lc = 0.5 * abs(np.dot(lc[:, 0], np.roll(lc[:, 1], -1)) - np.dot(lc[:, 1], np.roll(lc[:, 0], -1)))
    gx = R_lo[0] + (np.arange(n) + 0.5) * (R_hi[0] - R_lo[0]) / n
    gy = R_lo[1] + (np.arange(n) + 0.5) * (R_hi[1] - R_lo[1]) / n
    X, Y = np.meshgrid(gx, gy)
    V = net.value(np.stack([X.ravel(), Y.ravel()], 1))
    cell = (R_hi[0] - R_lo[0]) * (R_hi[1] - R_lo[1]) / n ** 2
    return float((V <= c).sum() * cell / area_lc)
