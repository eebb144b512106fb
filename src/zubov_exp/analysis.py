"""Pure functions on Algorithm 1 results: choosing M from the I-value gap, boundary checks."""

from __future__ import annotations

import math

import numpy as np

#: The paper's rule alpha * M = 20: tanh(20) = 1 - 4e-18, so a sample stopped at z = M reads
#: as V = 1 in float64, and nothing below M does.
ALPHA_TIMES_M = 20.0


def alpha_for(M: float, alpha: float | None = None) -> float:
    """``alpha`` where given, else the paper's ``20 / M``: the one place that rule is written."""
    return ALPHA_TIMES_M / M if alpha is None else float(alpha)


def suggest_M(I: np.ndarray, M_probe: float, max_above: float = 0.005) -> dict:
    """Suggest M from the gap between the converged cluster of I values and the rest.

    The paper picks M "large enough so that a gap exists between M and the cluster of
    I(x_i)" and "larger than I(x) for most states in D" (Example 1). Here: among the empty
    intervals between consecutive converged values (and between the largest one and
    ``M_probe``, the M the data were computed with) whose lower end leaves at most a fraction
    ``max_above`` of the converged samples above it, take the widest in ``log I`` and suggest
    its geometric midpoint, rounded up to two significant digits; alpha = 20 / M.

    Returns a dict with ``M``, ``alpha``, ``gap_low``, ``gap_high`` and ``n_above`` (converged
    samples with ``I > M``, which this M would call unstable).
    """
    v = np.sort(np.asarray(I, dtype=np.float64)[np.isfinite(I)])
    v = v[v > 0]
    if v.size == 0:
        return {"M": float(M_probe), "alpha": alpha_for(M_probe), "gap_low": float("nan"),
                "gap_high": float(M_probe), "n_above": 0}
    ends = np.append(v, M_probe)
    above = v.size - 1 - np.arange(v.size)  # converged values above v[j]
    allowed = np.nonzero(above <= max_above * v.size)[0]
    gaps = np.log(ends[allowed + 1]) - np.log(ends[allowed])
    j = int(allowed[np.argmax(gaps)])
    lo, hi = float(ends[j]), float(ends[j + 1])
    mid = math.sqrt(lo * hi)
    digits = 10 ** (math.floor(math.log10(mid)) - 1)
    M = math.ceil(mid / digits) * digits
    if not lo < M < hi:  # rounding can only push past hi when the gap is tiny
        M = mid
    return {"M": float(M), "alpha": alpha_for(M), "gap_low": lo, "gap_high": hi,
            "n_above": int((v > M).sum())}


def polyline_distance(points: np.ndarray, curve: np.ndarray) -> np.ndarray:
    """Distance from each of ``points`` (N, 2) to the closed polyline ``curve`` (K, 2)."""
    a = curve
    b = np.roll(curve, -1, axis=0)
    ab = b - a
    L2 = (ab * ab).sum(1)
    out = np.full(len(points), np.inf)
    for start in range(0, len(points), 1024):  # bounded memory: 1024 x K at a time
        p = points[start:start + 1024, None, :]
        s = np.clip(((p - a) * ab).sum(-1) / L2, 0.0, 1.0)
        proj = a + s[..., None] * ab
        out[start:start + 1024] = np.sqrt(((p - proj) ** 2).sum(-1)).min(1)
    return out


def inside_curve(points: np.ndarray, curve: np.ndarray) -> np.ndarray:
    """Whether each point lies inside the closed curve (matplotlib's even-odd path test)."""
    from matplotlib.path import Path

    return Path(curve).contains_points(points)
