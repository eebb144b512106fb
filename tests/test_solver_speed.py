"""The default path's speed-ups must not change a bit: stages written straight into the
stage buffer (``BatchedRK(rhs_out=True)``) give exactly the arrays of the plain path."""

import numpy as np
import torch

from zubov_exp.samplers import sample_box
from zubov_exp.solvers.rk import BatchedRK
from zubov_exp.solvers.tableau import TABLEAUS


def test_rhs_out_is_bit_identical(vdp):
    d = vdp.dim

    def rhs(y, out=None):
        fx, w = vdp.f_and_W(y[:, :d])
        return torch.cat([fx, w[:, None]], dim=1, out=out)

    y = torch.zeros((257, d + 1), dtype=torch.float64)
    y[:, :d] = torch.as_tensor(sample_box(vdp.region, 257, seed=4))
    k1 = rhs(y)
    h = torch.as_tensor(np.random.default_rng(0).uniform(1e-3, 0.3, 257))
    for tab in TABLEAUS.values():
        plain = BatchedRK(tab, rhs, rtol=1e-8, atol=1e-10).step(y, h, k1)
        fast = BatchedRK(tab, rhs, rtol=1e-8, atol=1e-10, rhs_out=True).step(y, h, k1)
        for a, b in zip(plain, fast):
            assert torch.equal(a, b), tab.name
