"""The RK core alone: tableau consistency, every order condition of each pair (rooted trees
up to the pair's order), and observed orders on an exact solution."""

import numpy as np
import pytest
import torch

from zubov_exp.solvers.rk import BatchedRK
from zubov_exp.solvers.tableau import TABLEAUS, error_norm

#: order of the embedded solution b - e (and b - e3 where there is one)
EMBEDDED = {"dopri5": (4, None), "tsit5": (4, None), "dop853": (5, 3)}


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_consistency(name):
    TABLEAUS[name].check(1e-12)


def _trees(order: int) -> dict[int, set]:
    """Rooted trees by number of nodes, each the sorted tuple of its subtrees."""
    def grow(t):  # every tree made from t by one more leaf
        out = {tuple(sorted(t + ((),)))}
        for i, sub in enumerate(t):
            out |= {tuple(sorted(t[:i] + (g,) + t[i + 1:])) for g in grow(sub)}
        return out

    by = {1: {()}}
    for n in range(2, order + 1):
        by[n] = set().union(*(grow(t) for t in by[n - 1]))
    return by


def _size(t) -> int:
    return 1 + sum(_size(s) for s in t)


def _gamma(t) -> int:
    return _size(t) * int(np.prod([_gamma(s) for s in t]))


def _stage_weights(t, a):
    """The vector whose dot with the weights is the elementary weight of tree t."""
    v = np.ones(a.shape[0])
    for s in t:
        v = v * (a @ _stage_weights(s, a))
    return v


def _order(weights, a, up_to: int) -> int:
    """The highest p <= up_to such that weights . Phi(t) = 1 / gamma(t) for every tree of
    at most p nodes (to 1e-13; the conditions' right sides go down to 1/40320)."""
    trees = _trees(up_to)
    for n in range(1, up_to + 1):
        res = max(abs(weights @ _stage_weights(t, a) - 1.0 / _gamma(t)) for t in trees[n])
        if res > 1e-13:
            return n - 1
    return up_to


def test_there_are_200_trees_up_to_order_8():
    assert [len(v) for v in _trees(8).values()] == [1, 1, 2, 4, 9, 20, 48, 115]


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_order_conditions(name):
    """b meets every order condition up to the stated order and not the next one (so the
    test would catch a wrong coefficient); b - e and b - e3 have the embedded orders."""
    tab = TABLEAUS[name]
    assert _order(tab.b, tab.a, tab.order + 1) == tab.order
    p, p3 = EMBEDDED[name]
    assert _order(tab.b - tab.e, tab.a, p + 1) == p
    if p3 is not None:
        assert _order(tab.b - tab.e3, tab.a, p3 + 1) == p3
    else:
        assert tab.e3 is None
    if tab.fsal:  # the last stage is f(y_new): its row of a is b
        np.testing.assert_array_equal(tab.a[-1], tab.b)


def _integrate_fixed(tab, h, T=1.0):
    # y' = y cos(t), written autonomously with t as a state: y = exp(sin t).
    def rhs(y):
        return torch.stack([y[:, 0] * torch.cos(y[:, 1]), torch.ones_like(y[:, 1])], 1)

    rk = BatchedRK(tab, rhs, rtol=1.0, atol=1.0)
    y = torch.tensor([[1.0, 0.0]], dtype=torch.float64)
    k1 = rhs(y)
    n = int(round(T / h))
    errs = []
    for _ in range(n):
        y_new, err, k_last = rk.step(y, torch.tensor([h], dtype=torch.float64), k1)
        errs.append(float(err))
        y, k1 = y_new, k_last
    return float(y[0, 0]) - np.exp(np.sin(T)), errs


#: (h, T) where the global error is well above round-off and in the asymptotic range
GLOBAL_RUN = {"dopri5": (0.1, 1.0), "tsit5": (0.1, 1.0), "dop853": (0.4, 2.0)}


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_global_order(name):
    tab = TABLEAUS[name]
    h, T = GLOBAL_RUN[name]
    e1, _ = _integrate_fixed(tab, h, T)
    e2, _ = _integrate_fixed(tab, h / 2, T)
    order = np.log2(abs(e1) / abs(e2))
    assert tab.order - 0.4 < order < tab.order + 0.7, order


def _one_step_estimates(tab, h):
    """The raw estimates h sum e_i k_i (and with e3) of one step of y' = y cos t from (1, 0)."""
    def f(y):
        return np.array([y[0] * np.cos(y[1]), 1.0])

    y = np.array([1.0, 0.0])
    K = np.zeros((tab.stages, 2))
    for r in range(tab.stages):
        K[r] = f(y + h * tab.a[r, :r] @ K[:r])
    est3 = None if tab.e3 is None else h * tab.e3 @ K
    return h * tab.e @ K, est3


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_error_estimates_scale_with_their_order(name):
    """Each estimate is the local error of an embedded solution of order p: ~ h^(p+1)."""
    tab = TABLEAUS[name]
    p, p3 = EMBEDDED[name]
    h = 0.1
    a, a3 = _one_step_estimates(tab, h)
    b, b3 = _one_step_estimates(tab, h / 2)
    assert p + 0.5 < np.log2(abs(a[0]) / abs(b[0])) < p + 1.6
    if p3 is not None:
        assert p3 + 0.5 < np.log2(abs(a3[0]) / abs(b3[0])) < p3 + 1.6


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_error_norm_scales_like_the_controller_assumes(name):
    """The norm the controller sees goes like h^(q + 1), q = min(order, error_order): h^5
    for the 5(4) pairs, h^8 for DOP853's combination (|err5|^2 / (0.1 |err3|) ~ h^12 / h^4),
    the exponent of dop853.f's controller."""
    tab = TABLEAUS[name]
    q = min(tab.order, tab.error_order)
    h = 0.025 if tab.e3 is not None else 0.05  # DOP853's norm reaches h^8 only for small h
    _, a = _integrate_fixed(tab, 2 * h, T=2 * h)
    _, b = _integrate_fixed(tab, h, T=h)
    assert q + 0.5 < np.log2(a[0] / b[0]) < q + 1.6


def test_error_norm_is_dop853s_combination_and_rejects_nan():
    e5, e3, n = np.array([4.0, 0.0, 0.0, np.nan]), np.array([1e4, 0.0, 5.0, 1.0]), 4
    got = error_norm(e5, e3, n)
    np.testing.assert_allclose(got[0], 4.0 / np.sqrt((4.0 + 100.0) * 4), rtol=1e-15)
    assert got[1] == 0.0 and got[2] == 0.0 and np.isnan(got[3])
    t = error_norm(torch.tensor(e5), torch.tensor(e3), n)  # the torch path's operand type
    np.testing.assert_allclose(t.numpy(), got, rtol=1e-15)
