"""Algorithm 1 on NE39: the batched solver against scipy DOP853 at rtol = atol = 1e-12."""

import numpy as np
import pytest

from zubov_exp import Status, load_system, zubov_values
from zubov_exp.samplers import sample_box


@pytest.fixture(scope="module")
def ne39():
    return load_system("ne39")


def test_batched_matches_dop853_on_100_samples(ne39):
    x0 = sample_box(ne39.region, 100, seed=11)
    kw = dict(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
    fast = zubov_values(ne39, x0, **kw)
    ref = zubov_values(ne39, x0, solver="scipy", rtol=1e-12, atol=1e-12, **kw)
    np.testing.assert_array_equal(fast.status, ref.status)  # stable/unstable verdicts agree
    ok = ref.V < 0.99
    diff = np.abs(fast.V - ref.V)[ok]
    print(f"NE39: {ok.sum()} of 100 with V < 0.99, max |dV| = {diff.max():.3e}; "
          f"{(fast.status == Status.EXCEEDED_M).sum()} unstable")
    assert ok.sum() >= 50
    assert diff.max() <= 1e-5
    assert (fast.status != Status.CONVERGED).any()  # the sample includes unstable points


def test_state_of_wrong_length_is_rejected(ne39):
    with pytest.raises(ValueError, match=r"shape \(N, 20\).*got shape \(4, 19\)"):
        zubov_values(ne39, np.zeros((4, 19)), M=250)


def test_torch_and_numpy_vector_fields_agree(ne39):
    import torch

    x = sample_box(ne39.region, 50, seed=2)
    np.testing.assert_allclose(ne39.f(torch.as_tensor(x)).numpy(), ne39.f(x), rtol=0, atol=1e-10)


def test_numpy_overrides_are_accepted():
    s = load_system("ne39", D=np.full(10, 90.0))
    np.testing.assert_array_equal(s.D, np.full(10, 90.0))


def test_cli_rejects_bad_damping(tmp_path):
    import subprocess
    import sys

    from zubov_exp.paths import REPO_ROOT

    p = subprocess.run([sys.executable, "-m", "zubov_exp", "+experiment=ne39_ivalues",
                        "system.D=-1", "tracking.enabled=false", f"paths.outputs={tmp_path}"],
                       capture_output=True, text=True, cwd=REPO_ROOT, timeout=120)
    assert p.returncode == 2
    assert "damping D must be finite and >= 0, got D=-1" in p.stderr
