"""The tolerance policy of ``tests/numerics.py`` holds where it should and fails past it."""

import numpy as np
import pytest

from tests.numerics import EPS, VNN_ULPS, assert_close_ulps, assert_same_verdicts, near


def test_values_within_the_allowed_ulps_pass_and_one_more_fails():
    ref = np.array([0.0, 1e-3, 0.5, 1.0])
    assert_close_ulps(ref + VNN_ULPS * EPS * np.array([1, -1, 1, -1]), ref)
    for k in range(len(ref)):
        bad = ref.copy()
        bad[k] += (VNN_ULPS + 1) * EPS  # ulp(1) units: 65 * 2.2e-16 is exact in float64 here
        with pytest.raises(AssertionError, match=r"1 values differ by up to 65\.0 ulp\(1\)"):
            assert_close_ulps(bad, ref)


def test_a_tighter_budget_and_non_finite_values():
    assert_close_ulps([1.0 - EPS], [1.0], ulps=1)
    with pytest.raises(AssertionError, match="more than the 0 allowed"):
        assert_close_ulps([1.0 - EPS], [1.0], ulps=0)
    assert_close_ulps([np.inf, 2.0], [np.inf, 2.0])
    with pytest.raises(AssertionError):
        assert_close_ulps([np.nan, 2.0], [1.0, 2.0])
    with pytest.raises(AssertionError):
        assert_close_ulps([1.0, 2.0], [1.0])


def test_verdicts_may_differ_only_within_the_tolerance_of_the_level():
    level = 0.99
    values = np.array([level - VNN_ULPS * EPS / 2, 0.5, level + 1e-9])
    ref = values < level
    got = ref.copy()
    got[0] = not got[0]  # within the tolerance: allowed
    assert_same_verdicts(got, ref, values, level)
    assert near(values, level).tolist() == [True, False, False]
    for k in (1, 2):  # away from the level: a flip fails
        got = ref.copy()
        got[k] = not got[k]
        with pytest.raises(AssertionError, match="1 verdicts differ away from level 0.99"):
            assert_same_verdicts(got, ref, values, level)
