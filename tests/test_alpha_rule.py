"""alpha = 20 / M is written once (zubov_exp.analysis.alpha_for) and read everywhere."""

import numpy as np
import pytest

from zubov_exp.analysis import ALPHA_TIMES_M, alpha_for, suggest_M
from zubov_exp.config import ZubovConfig


def test_the_rule_and_an_explicit_alpha():
    assert ALPHA_TIMES_M == 20.0
    assert alpha_for(250.0) == pytest.approx(0.08, rel=1e-15) and alpha_for(200.0, 0.3) == 0.3
    assert 1.0 - np.tanh(alpha_for(200.0) * 200.0) < 1e-17  # z = M reads as V = 1


def test_config_and_suggested_M_use_it():
    assert ZubovConfig(M=250.0).alpha_value == alpha_for(250.0)
    assert ZubovConfig(M=250.0, alpha=0.5).alpha_value == 0.5
    I = np.r_[np.linspace(1.0, 30.0, 200), np.inf]
    out = suggest_M(I, M_probe=500.0)
    assert out["alpha"] == alpha_for(out["M"]) and 30.0 < out["M"] < 500.0
