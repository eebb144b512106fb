"""Full-size runs (``make test-slow``): the paper's Example 1 and the NE39 I-value study."""

import pytest

from zubov_exp.app import run


@pytest.mark.slow
def test_example_1_at_paper_size(app_cfg):
    out = run(app_cfg("sampler.n=3000", "levelcurves.n=201", "tracking.enabled=false"))
    iv, lc = out["ivalues"], out["levelcurves"]
    assert iv["n_samples"] == 3000
    assert iv["gap_low"] < iv["suggested_M"] < iv["gap_high"]
    assert iv["suggested_M"] > 80  # the paper: any M > 80 lies in the gap
    assert lc["n_misclassified"] == 0 and lc["n_checked"] > 39000


@pytest.mark.slow
def test_ne39_stable_fraction_matches_the_papers_implied_92_percent(app_cfg):
    out = run(app_cfg("sampler.n=6000", "stages=[ivalues]", "tracking.enabled=false",
                      experiment="ne39_ivalues"))
    iv = out["ivalues"]
    # the paper's data-set sizes imply 5,523 of 6,000 stable (92.05 %); binomial sd ~0.35 %
    assert 0.905 < iv["stable_fraction"] < 0.935
    assert iv["n_time_cap"] == 0 and iv["n_diverged"] == 0
