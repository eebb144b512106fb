"""Statistical certificate (any dimension): a level ``c`` below which, on fresh Algorithm 1
samples, the one-sided 95 % Clopper-Pearson upper bound on ``P(unstable | V_NN <= c)`` is at
most ``epsilon``.

What it supports: for a level fixed in advance, with probability >= 95 % over the samples,
the fraction of the region's volume inside ``{V_NN <= c}`` that is unstable (by Algorithm 1's
labels) is at most the bound. What it does not: it is no proof about any single state; the
largest such ``c`` is chosen on the same samples (a scan over nested sets), so the 95 % holds
for each level separately, not for the scanned maximum (a second fresh sample at that ``c``
gives the strict statement); and it inherits Algorithm 1's labels (M, the time cap).

A sample outside the model's region (``model.in_region``; none where the model was trained on
``system.region`` or a larger box) counts as the model calls it: unstable, i.e. never inside
``{V_NN <= c}``; ``n_outside_region`` says how many there were.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

CONFIDENCE = 0.95


@dataclass
class StatisticalCertificate:
    level: float | None
    epsilon: float
    confidence: float
    n: int
    n_below: int
    n_unstable_below: int
    bound: float | None
    fraction_of_region: float
    fraction_of_stable: float
    n_stable: int
    seed: int
    M: float
    alpha: float
    seconds: float
    kind: str = "statistical"
    #: the model's own verdict (``V_NN < 0.99`` inside its region, as ``predict_doa`` with the
    #: default level; not an attached certificate's, so the result does not depend on one) on
    #: the same fresh samples against their labels:
    #: :func:`~zubov_exp.metrics.regression.verdict_confusion`
    verdict: dict = field(default_factory=dict)
    #: samples outside the model's region (called unstable, never below the level)
    n_outside_region: int = 0
    #: the samples' V_NN and labels (for the figure; not written to JSON)
    samples: dict = field(default_factory=dict, repr=False)

    def to_dict(self) -> dict:
        out = asdict(self)
        out.pop("samples")
        return out


def cp_upper(k: np.ndarray, m: np.ndarray, confidence: float = CONFIDENCE) -> np.ndarray:
    """One-sided Clopper-Pearson upper bound on a binomial proportion: ``k`` of ``m``.

    ``Beta(1 - a; k + 1, m - k)`` quantile at ``a = 1 - confidence``, and 1 where ``k = m``.
    With ``k = 0`` it equals ``1 - a^(1/m)``.
    """
    from scipy.stats import beta

    k, m = np.asarray(k, dtype=np.float64), np.asarray(m, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        b = beta.ppf(confidence, k + 1, np.maximum(m - k, 1e-300))
    return np.where(k >= m, 1.0, b)


def n_needed(epsilon: float, confidence: float = CONFIDENCE) -> int:
    """Smallest ``n`` with ``cp_upper(0, n) <= epsilon``: ``ceil(ln(1-conf) / ln(1-eps))``."""
    n = math.ceil(math.log(1.0 - confidence) / math.log1p(-epsilon))
    while cp_upper(0, n, confidence) > epsilon:  # guard the float rounding of the ceiling
        n += 1
    return int(n)


def largest_level(v_nn: np.ndarray, unstable: np.ndarray, epsilon: float,
                  confidence: float = CONFIDENCE) -> tuple[float | None, int, int, float | None]:
    """The largest sampled ``c`` with ``cp_upper(#unstable <= c, #<= c) <= epsilon``.

    Candidates are the distinct sampled values of ``V_NN`` (the set ``{V_NN <= c}`` only
    changes there). Returns ``(c, n_below, n_unstable_below, bound)``; ``c`` is ``None`` when
    no level qualifies.
    """
    order = np.argsort(v_nn, kind="stable")
    v, u = v_nn[order], unstable[order].astype(np.int64)
    m = np.arange(1, v.size + 1)
    k = np.cumsum(u)
    last_of_tie = np.append(v[1:] > v[:-1], True)
    bound = cp_upper(k, m, confidence)
    ok = np.nonzero((bound <= epsilon) & last_of_tie)[0]
    if ok.size == 0:
        return None, 0, 0, None
    j = int(ok[-1])
    return float(v[j]), int(m[j]), int(k[j]), float(bound[j])


def certify_statistical(model, system, n: int, *, epsilon: float = 0.01, seed: int = 20_261_216,
                        M: float | None = None, alpha: float | None = None,
                        labels=None, **solver_kw) -> StatisticalCertificate:
    """The statistical certificate of ``model`` on ``n`` fresh uniform samples of the region.

    Parameters
    ----------
    model : ZubovModel or CompositeModel
        ``model(x)`` gives ``V_NN``; ``model.dim`` must equal ``system.dim``;
        ``model.in_region(x)`` (where it has one) the samples it calls at all.
    system : System
        Samples are drawn uniformly from ``system.region`` with ``seed`` (use a seed that no
        data set used).
    n : int
        Number of samples; must be at least :func:`n_needed` ``(epsilon)``.
    epsilon : float
        Bound on ``P(unstable | V_NN <= c)``, in (0, 1).
    M, alpha : float, optional
        Algorithm 1's constants; default the model's.
    labels : callable, optional
        ``labels(x) -> bool array`` (True = unstable) in place of Algorithm 1 (tests).
    """
    from zubov_exp.metrics.regression import verdict_confusion
    from zubov_exp.models.io import DEFAULT_LEVEL
    from zubov_exp.samplers import sample_box

    dim = getattr(model, "dim", None)
    if dim != system.dim:
        raise ValueError(f"model dimension {dim} != system {system.name!r} dimension {system.dim}")
    if not (isinstance(epsilon, (int, float)) and 0 < epsilon < 1):
        raise ValueError(f"epsilon must lie in (0, 1), got {epsilon!r}")
    need = n_needed(epsilon)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < need:
        raise ValueError(f"n = {n!r} is too small: the {CONFIDENCE:.0%} bound can reach "
                         f"epsilon = {epsilon:g} only with n >= {need} samples")
    M = float(M if M is not None else model.M)
    alpha = float(alpha if alpha is not None else model.alpha)
    t0 = time.perf_counter()
    x = sample_box(system.region, int(n), kind="uniform", seed=seed)
    if labels is None:
        from zubov_exp.solvers import zubov_values

        res = zubov_values(system, x, M=M, alpha=alpha, **solver_kw)
        unstable = ~res.converged
    else:
        unstable = np.asarray(labels(x), dtype=bool)
    v_nn = np.asarray(model(x), dtype=np.float64)
    # a model without a region (a test's stand-in) is taken as covering system.region
    inside = (np.asarray(model.in_region(x), dtype=bool) if hasattr(model, "in_region")
              else np.ones(len(x), dtype=bool))
    # the level's set is {x in region: V_NN(x) <= c}: outside states are never in it
    c, n_below, k, bound = largest_level(v_nn[inside], unstable[inside], epsilon)
    below = (v_nn <= c) & inside if c is not None else np.zeros(len(x), bool)
    stable = ~unstable
    return StatisticalCertificate(
        level=c, epsilon=float(epsilon), confidence=CONFIDENCE, n=int(n), n_below=n_below,
        n_unstable_below=k, bound=bound, fraction_of_region=float(below.mean()),
        fraction_of_stable=float((below & stable).sum() / max(stable.sum(), 1)),
        n_stable=int(stable.sum()), seed=int(seed), M=M, alpha=alpha,
        seconds=time.perf_counter() - t0,
        verdict=verdict_confusion(v_nn, unstable.astype(np.float64), DEFAULT_LEVEL,
                                  in_region=inside),
        n_outside_region=int((~inside).sum()),
        samples={"v_nn": v_nn, "unstable": unstable, "in_region": inside})
