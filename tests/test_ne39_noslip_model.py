"""The shipped no-slip NE39 model (issue 11, item 2) on fresh samples of R.

3,000 uniform samples with a seed that no data set and no certificate uses, labelled by
Algorithm 1 in the no-slip notion (itself checked against scipy time-domain runs in
``tests/test_noslip.py``). The acceptance numbers are measured on 6,000 and 20,000 samples
(``paper_figures/metrics/ne39_noslip/evaluate.json``, ``certificate.json``: 4.6 % and 4.1 %
false stable, 1.4 % and 1.5 % false unstable); at 3,000 samples (~330 unstable) the bounds
here are a guard with room for the draw: a model with a true 5 % false-stable rate exceeds
7.5 % with probability ~3 % (binomial), and the resync-trained ``models/ne39`` fails it
(``ZUBOV_NOSLIP_MODEL=models/ne39`` runs the test on another folder).

Slow (Algorithm 1 on 3,000 NE39 samples); run after the ``ne39_noslip`` stage shipped a model.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import zubov_exp as zx
from zubov_exp.samplers import sample_box

MODEL = Path(os.environ.get("ZUBOV_NOSLIP_MODEL",
                           Path(__file__).resolve().parents[1] / "models" / "ne39_noslip"))
pytestmark = pytest.mark.slow


def test_noslip_model_verdicts_on_fresh_samples():
    if not MODEL.exists():
        pytest.skip("models/ne39_noslip not exported yet (python -m zubov_exp +experiment=ne39_noslip)")
    model = zx.load_model(MODEL)
    system = zx.load_system("ne39", stability="no_slip")
    x = sample_box(system.region, 3000, seed=424242)
    unstable = ~zx.zubov_values(system, x, M=model.M, alpha=model.alpha).converged
    called = model.predict_doa(x)
    false_stable = np.sum(called & unstable) / np.sum(unstable)
    false_unstable = np.sum(~called & ~unstable) / np.sum(~unstable)
    assert 200 < unstable.sum() < 500  # about 11 % of R is no-slip unstable
    assert false_stable <= 0.075, f"false stable {false_stable:.2%}"
    assert false_unstable <= 0.03, f"false unstable {false_unstable:.2%}"
