"""The quadratic Lyapunov region of a system from equations, grown by interval branch and bound
on the annulus outside the Taylor bound's region (certify.fields.grow_quadratic_region): a known
answer, a pointwise check with the exact f, and a false claim refused by the Arb re-check."""

from __future__ import annotations

import numpy as np
import pytest

import zubov_exp as zx
from zubov_exp.systems import ExpressionSystem

flint = pytest.importorskip("flint")


def _cubic():
    """``x1' = -x1 + x1^3, x2' = -x2``: P = I / 2, ``dq/dt = -x1^2 (1 - x1^2) - x2^2``, which
    vanishes at (+-1, 0), so the largest ``{q <= R}`` with ``dq/dt < 0`` has ``R -> 1/2``."""
    return ExpressionSystem(states=["x1", "x2"], f=["-x1 + x1**3", "-x2"], equilibrium=[0, 0],
                            region={"low": [-2, -2], "high": [2, 2]}, name="cubic")


def test_grown_region_of_a_cubic_system_is_just_below_the_exact_one():
    from zubov_exp.certify.fields import field_for

    fld = field_for(_cubic())
    taylor = fld.quadratic_region(grow=False)
    reg = fld.quadratic_region()
    assert np.allclose(reg.P, 0.5 * np.eye(2), atol=1e-12)
    # sound: below 1/2, where dq/dt = 0 at (1, 0); tight: within 2 % of it
    assert 0.49 < reg.r < 0.5, reg.r
    assert taylor.r < 0.8 * reg.r  # the Taylor bound alone proves much less
    ann = reg.proof["annulus"]
    assert ann["r_inner"] == taylor.r and ann["recheck"]["n_failed"] == 0
    assert reg.proof["r"] == reg.r


@pytest.mark.parametrize("name", ["vdp_mu3", "two_machine"])
def test_grown_region_decreases_on_dense_points_with_the_exact_f(name):
    """Independent of the interval code: ``d/dt (x - x_e)'P(x - x_e) < 0`` at random points of
    the grown Omega, with the system's own float f; and it is several times the Taylor one."""
    from zubov_exp.certify.fields import field_for

    system = zx.load_system(name)
    fld = field_for(system)
    reg = fld.quadratic_region()
    assert reg.r > 5 * fld.quadratic_region(grow=False).r
    w, U = np.linalg.eigh(reg.P)
    rng = np.random.default_rng(11)
    u = rng.normal(size=(40000, 2))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    # half the points near the boundary ellipse, where the proof is tightest
    s = np.concatenate([rng.uniform(0, 1, 20000), rng.uniform(0.98, 1, 20000)])[:, None]
    d = (u * np.sqrt(s) * np.sqrt(reg.r / w)) @ U.T
    xe = system.equilibrium
    dq = 2 * np.einsum("ni,ij,nj->n", d, reg.P, system.f(xe + d))
    assert np.all(dq[np.linalg.norm(d, axis=1) > 1e-9] < 0)


def test_arb_recheck_refuses_a_region_too_large():
    """The re-check of the annulus boxes, given an R above the true 1/2 of the cubic system,
    finds a box where dq/dt < 0 fails and raises, naming the annulus."""
    from zubov_exp.certify.fields import _recheck_annulus, field_for

    fld = field_for(_cubic())
    taylor = fld.quadratic_region(grow=False)
    g = np.linspace(-1.5, 1.5, 33)
    a, b = (v.ravel() for v in np.meshgrid(np.arange(32), np.arange(32), indexing="ij"))
    lo, hi = np.stack([g[a], g[b]], 1), np.stack([g[a + 1], g[b + 1]], 1)
    with pytest.raises(ValueError, match=r"Arb re-check of dq/dt < 0 on the annulus .* failed"):
        _recheck_annulus(fld, taylor.P, taylor.center, taylor.r, 0.6, lo, hi)


# ---- the inner level c0 as a fraction of V_NN's minimum on the region's boundary -------------

def test_c0_fraction_sets_the_inner_level(monkeypatch):
    """certify_formal's default c0 is c0_fraction times min V_NN on the boundary ellipse: the
    branch and bound receives 0.9 / 0.7 times the c0 of the default fraction."""
    from test_certify import _bowl

    from zubov_exp.certify import CertificationError, certify_formal, formal

    seen = []

    def stop(*args, c0, **kwargs):
        seen.append(c0)
        raise CertificationError("stopped by the test")

    monkeypatch.setattr(formal, "_lyapunov", stop)
    system = zx.load_system("vdp")
    for frac in (0.7, 0.9):
        with pytest.raises(CertificationError, match="stopped by the test"):
            certify_formal(_bowl(), system, c0_fraction=frac, recheck=False)
    assert seen[0] > 0
    assert seen[1] / seen[0] == pytest.approx(0.9 / 0.7, rel=1e-12)


@pytest.mark.parametrize("bad", [0.0, 1.0, -0.5, float("nan")])
def test_c0_fraction_outside_the_unit_interval_is_refused(bad, tmp_path, capsys):
    from test_certify import _bowl

    from zubov_exp.certify import certify_formal
    from zubov_exp.certify.__main__ import main

    with pytest.raises(ValueError, match=r"c0_fraction must lie in \(0, 1\), got"):
        certify_formal(_bowl(), zx.load_system("vdp"), c0_fraction=bad)
    out = tmp_path / "c.json"
    rc = main(["--model", "models/vdp", "--system", "vdp", "--kind", "formal",
               "--c0-fraction", str(bad), "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and not out.exists()
    assert len(err) == 1 and "c0_fraction must lie in (0, 1)" in err[0]
