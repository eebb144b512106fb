"""Acceptance of the shipped van der Pol model (issue 11, item 3), checked against the exact
limit cycle (scipy DOP853, computed independently of the model and of Algorithm 1): its
``predict_doa`` region has no point farther than 0.02 outside the cycle on a 201 x 201 grid
of [-3, 3]^2, and its RMSE on fresh points with V < 0.99 is at most 2e-3.

Slow (the limit cycle and Algorithm 1 labels); run after the ``vdp_nn`` stage shipped a model.
``ZUBOV_VDP_MODEL=<folder>`` checks another model folder (a scratch run's export) instead.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import zubov_exp as zx
from zubov_exp.analysis import inside_curve, polyline_distance
from zubov_exp.samplers import grid_2d, sample_box

MODEL = Path(os.environ.get("ZUBOV_VDP_MODEL",
                           Path(__file__).resolve().parents[1] / "models" / "vdp"))
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def model():
    return zx.load_model(MODEL)


@pytest.fixture(scope="module")
def system():
    return zx.load_system("vdp")


def test_predict_doa_stays_inside_the_limit_cycle(model, system):
    _, _, pts = grid_2d(system.region, 201)
    lc = system.limit_cycle()
    stable = model.predict_doa(pts)
    outside_far = stable & ~inside_curve(pts, lc) & (polyline_distance(pts, lc) > 0.02)
    assert outside_far.sum() == 0, f"{outside_far.sum()} grid points called stable outside"


def test_rmse_on_the_inner_doa(model, system):
    x = sample_box(system.region, 4000, kind="uniform", seed=424242)
    V = zx.zubov_values(system, x, M=model.M, alpha=model.alpha).V
    inner = V < 0.99
    rmse = float(np.sqrt(np.mean((model(x[inner]) - V[inner]) ** 2)))
    assert inner.sum() > 1000
    assert rmse <= 2e-3, f"RMSE {rmse:.4g} on {inner.sum()} points with V < 0.99"
