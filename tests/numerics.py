"""The suite's tolerance policy for floats that two code paths compute.

Exact equality holds only where the same arithmetic runs in the same order: a resumed job,
shards, a save/load round trip, one function called twice. Two code paths that evaluate the
same network with another call shape (batch or block size, one state or many, another thread
count) let the BLAS sum each dot product in another order, and which order it takes depends
on the CPU: MKL and oneDNN pick their kernels per CPU model and row count. On an AMD EPYC,
3 of 8,194 V_NN values came out 1 ulp apart where the Intel machines that wrote the first
tests saw none. So such comparisons use :func:`assert_close_ulps` and
:func:`assert_same_verdicts`, never ``np.array_equal``.

The unit is ``ulp(1.0) = 2.2e-16``: V_NN lies in [0, 1], and a dot product's rounding error
scales with the size of its terms, not of its result, so a relative tolerance would be
meaningless for V near 0. :data:`VNN_ULPS` = 64 because reordering the sum of every dot
product of a shipped model after its first layer (a permutation of its hidden units, a
larger change of order than another kernel's blocking makes) moved V by at most 44 ulp(1) on 20,000 states of its region
(``models/vdp``'s classifier; ``models/ne39`` at most 32; measured on this machine's CPU with
one torch thread), while another blocking moves it by 0 to 1 ulp(1).
"""

from __future__ import annotations

import numpy as np

EPS = float(np.finfo(np.float64).eps)  # ulp(1.0)
#: V_NN values of two code paths may differ by at most this many ulp(1.0), see above.
VNN_ULPS = 64
VNN_TOL = VNN_ULPS * EPS


def assert_close_ulps(got, ref, ulps: int = VNN_ULPS, *, what: str = "") -> None:
    """``|got - ref| <= ulps * ulp(1.0)`` elementwise (same shape, both finite where one is)."""
    got, ref = np.asarray(got, dtype=np.float64), np.asarray(ref, dtype=np.float64)
    assert got.shape == ref.shape, (what, got.shape, ref.shape)
    assert np.array_equal(np.isfinite(got), np.isfinite(ref)), what
    ok = np.isfinite(ref)
    diff = np.abs(got[ok] - ref[ok])
    worst = float(diff.max() / EPS) if diff.size else 0.0
    assert worst <= ulps, f"{what}: {int((diff > ulps * EPS).sum())} values differ by up to " \
                          f"{worst:.1f} ulp(1), more than the {ulps} allowed"


def near(values, level: float, ulps: int = VNN_ULPS) -> np.ndarray:
    """Rows whose value lies within the tolerance of ``level``: there a verdict may flip."""
    return np.abs(np.asarray(values, dtype=np.float64) - level) <= ulps * EPS


def assert_same_verdicts(got, ref, values, level: float, ulps: int = VNN_ULPS,
                         *, what: str = "") -> None:
    """Boolean verdicts ``got`` and ``ref`` agree on every row whose ``values`` (the
    reference's) lie further than the tolerance from the ``level`` they were judged at."""
    got, ref = np.asarray(got, dtype=bool), np.asarray(ref, dtype=bool)
    assert got.shape == ref.shape, (what, got.shape, ref.shape)
    bad = (got != ref) & ~near(values, level, ulps)
    assert not bad.any(), f"{what}: {int(bad.sum())} verdicts differ away from level {level}"
