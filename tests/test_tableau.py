"""The RK core alone: tableau consistency and observed orders on an exact solution."""

import numpy as np
import pytest
import torch

from zubov_exp.solvers.rk import BatchedRK
from zubov_exp.solvers.tableau import TABLEAUS


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_consistency(name):
    TABLEAUS[name].check(1e-12)


def _integrate_fixed(tab, h, T=1.0):
    # y' = -y^2 + cos(t) written autonomously with t as a state; exact solution unknown, so
    # use y' = y cos(t): y = exp(sin t).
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


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_global_order_is_five(name):
    tab = TABLEAUS[name]
    e1, _ = _integrate_fixed(tab, 0.1)
    e2, _ = _integrate_fixed(tab, 0.05)
    order = np.log2(abs(e1) / abs(e2))
    assert 4.6 < order < 5.6, order


@pytest.mark.parametrize("name", sorted(TABLEAUS))
def test_error_estimate_scales_like_h5(name):
    tab = TABLEAUS[name]
    _, a = _integrate_fixed(tab, 0.1, T=0.1)
    _, b = _integrate_fixed(tab, 0.05, T=0.05)
    # local error of the embedded 4th-order solution ~ h^5
    order = np.log2(a[0] / b[0])
    assert 4.5 < order < 5.6, order
