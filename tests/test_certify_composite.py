"""Formal certificates of classifier + regressor composites (``certify_formal`` on a
``CompositeModel``): the affine-form enclosure against dense grids, the composite proof on toy
composites with a known answer, refusals, and the certified set against the exact limit cycle."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from test_certify import assert_certified_set_holds_on_grid, assert_encloses_dense_grid, fitted_quadratic, random_boxes

import zubov_exp as zx
from zubov_exp.certify.bounds import TanhMLP, lie_derivative
from zubov_exp.models.composite import CompositeModel
from zubov_exp.models.config import NetworkConfig
from zubov_exp.models.io import ZubovModel
from zubov_exp.models.network import ZubovNet

flint = pytest.importorskip("flint")

BOX = ([-3.0, -3.0], [3.0, 3.0])


def _wrap(net):
    return ZubovModel(net, *BOX, system="vdp", alpha=0.1, M=200.0)


@pytest.fixture(scope="module")
def quadratic():
    """A 1 x 16 tanh regressor fitted to x'Px / 10 (P: the linearisation's Lyapunov matrix)."""
    return fitted_quadratic(n_points=1500, max_iter=120)


def _box_classifier(a, s=10.0, k=2.0):
    """Logit ``k (tanh s(x1 - a) - tanh s(x1 + a) + tanh s(x2 - a) - tanh s(x2 + a) + 3)``:
    about -k inside the square ``|x1|, |x2| < a`` (p < 1/2, 'stable'), >= about k outside."""
    net = ZubovNet(2, NetworkConfig(depth=1, width=4, output="sigmoid"), *BOX)
    w = 3.0 * s  # the features are x / 3
    with torch.no_grad():
        net.hidden[0].weight.copy_(torch.tensor([[w, 0], [w, 0], [0, w], [0, w]]))
        net.hidden[0].bias.copy_(torch.tensor([-s * a, s * a, -s * a, s * a]))
        net.out.weight.copy_(torch.tensor([[k, -k, k, -k]]))
        net.out.bias.copy_(torch.tensor([3.0 * k]))
    return _wrap(net)


def _grid(n=301):
    g = np.linspace(-3, 3, n)
    X, Y = np.meshgrid(g, g)
    return np.stack([X.ravel(), Y.ravel()], 1)


# ---- the affine-form enclosure ----------------------------------------------------------------

@pytest.mark.parametrize("width,scale", [(0.3, 1.0), (0.02, 1.0), (0.05, 2.5)])
def test_affine_enclosure_contains_dense_grid_and_is_tighter(width, scale):
    model, net, fld, lo, hi = random_boxes(width, scale)
    (V_lo, V_hi), G = net.enclose_affine(lo, hi)
    D = lie_derivative(G, fld.interval(lo, hi))
    (W_lo, W_hi), H = net.enclose(lo, hi)
    assert_encloses_dense_grid(model, lo, hi, (V_lo, V_hi), G, D)
    # never wider than the interval form's value (it is intersected with the same mean-value
    # form), and its gradient enclosure is no wider on average
    assert np.all(V_hi - V_lo <= W_hi - W_lo + 1e-15)
    assert np.mean(G[1] - G[0]) <= np.mean(H[1] - H[0]) * (1 + 1e-9)


@pytest.mark.parametrize("width,scale", [(0.2, 1.0), (0.01, 2.5)])
def test_affine_lie_derivative_contains_dense_grid_and_is_tighter(width, scale):
    """:func:`lie_derivative_affine` on a system from equations (two_machine's field, its
    Jacobian's interval extension against the exact Jacobian): grad V . f at dense points of
    each box (central differences times the exact f) lies in it, and on small boxes it is
    narrower than the interval product :func:`lie_derivative`."""
    from test_certify import _grad_fd

    from zubov_exp.certify import interval as ia
    from zubov_exp.certify.bounds import lie_derivative_affine
    from zubov_exp.certify.fields import field_for

    system = zx.load_system("two_machine")
    fld = field_for(system)
    model, net, _, lo, hi = random_boxes(width, scale)
    _, G, g = net.enclose_affine(lo, hi, forms=True)
    J = fld.jacobian_interval(ia.down(g.m - g.rad), ia.up(g.m + g.rad))
    D = lie_derivative_affine(g, fld.interval(g.m, g.m), J)
    Di = lie_derivative(G, fld.interval(lo, hi))
    s = np.linspace(0, 1, 7)
    for a in s:
        for b in s:
            x = lo + np.stack([a * (hi[:, 0] - lo[:, 0]), b * (hi[:, 1] - lo[:, 1])], 1)
            dv = (_grad_fd(model, x) * system.f(x)).sum(1)
            assert np.all((D[0] - 1e-5 <= dv) & (dv <= D[1] + 1e-5))
            jx = np.asarray(system.jacobian(x))
            assert np.all((J[0] <= jx) & (jx <= J[1]))
    if width < 0.1:
        assert np.median(D[1] - D[0]) < np.median(Di[1] - Di[0])


def test_logits_of_a_classifier_are_its_pre_sigmoid_output():
    clf = _box_classifier(0.9)
    x = np.random.default_rng(5).uniform(-3, 3, (400, 2))
    z = TanhMLP.logits_of(clf).value(x)
    np.testing.assert_allclose(1 / (1 + np.exp(-z)), clf(x), rtol=0, atol=1e-13)
    with pytest.raises(ValueError, match="output"):
        TanhMLP.from_model(clf)  # a sigmoid output is not a V_NN for the Lyapunov part


# ---- composite certificates ---------------------------------------------------------------------

def test_composite_certificate_on_a_toy_composite_has_the_known_level(quadratic):
    """Classifier 'stable' only on about [-0.9, 0.9]^2: D (chosen from it) is small, so the
    level is capped by condition 4 on D's boundary: c <= min of r on the boundary of D, and
    close to it. The composite's certified set is the model's {V_NN <= c} and lies in the DOA."""
    from zubov_exp.analysis import inside_curve
    from zubov_exp.certify import certify_formal

    system = zx.load_system("vdp")
    model = CompositeModel(_box_classifier(0.9), quadratic, 0.5)
    cert = certify_formal(model, system, min_width=0.02, area_grid=201, domain_grid=301)
    d = cert.to_dict()
    D_lo, D_hi = np.array(d["domain"]["low"]), np.array(d["domain"]["high"])
    assert d["domain"]["source"] == "auto"
    assert np.all(D_lo < -0.85) and np.all(D_lo > -1.3) and np.all(D_hi > 0.85) and np.all(D_hi < 1.3)
    cls = d["classifier"]
    assert cls["n_boxes"] >= cls["n_closed"] > 0 and cls["min_logit_margin"] > 0
    assert cls["recheck"]["n_failed"] == 0 and cls["recheck"]["n_checked"] >= cls["n_closed"]
    # the boundary of D, densely
    t = np.linspace(0, 1, 4001)[:, None]
    edges = np.concatenate([D_lo + t * [D_hi[0] - D_lo[0], 0], D_lo + t * [0, D_hi[1] - D_lo[1]],
                            D_hi - t * [D_hi[0] - D_lo[0], 0], D_hi - t * [0, D_hi[1] - D_lo[1]]])
    r_edge = quadratic(edges).min()
    assert cert.c0 < cert.level <= r_edge
    assert cert.level > r_edge - 0.03
    pts = _grid()
    inside = model(pts) <= cert.level
    assert inside.sum() > 100
    assert inside_curve(pts[inside], system.limit_cycle()).all()
    assert np.all(np.all((pts[inside] >= D_lo) & (pts[inside] <= D_hi), axis=1))
    # the fraction is the composite's set (the model's own values), not the regressor's
    assert 0 < cert.certified_fraction_of_doa <= d["domain"]["fraction_of_doa_regressor_set"]


def test_composite_with_a_given_domain_too_small_is_refused(quadratic):
    """D = [-0.6, 0.6]^2 while the classifier says stable up to |x| ~ 0.9: the classifier part
    cannot be proven on R \\ D, so no certificate."""
    from zubov_exp.certify import CertificationError, certify_formal

    model = CompositeModel(_box_classifier(0.9), quadratic, 0.5)
    with pytest.raises(CertificationError, match="classifier says unstable"):
        certify_formal(model, zx.load_system("vdp"), domain=([-0.6, -0.6], [0.6, 0.6]),
                       min_width=0.01)
    with pytest.raises(ValueError, match="inside the region"):
        certify_formal(model, zx.load_system("vdp"), domain=([-4, -1], [1, 1]))


def test_composite_whose_classifier_calls_unstable_points_stable_is_refused(quadratic):
    """The classifier says 'stable' on [-2.6, 2.6]^2, which holds unstable points beyond the
    limit cycle (e.g. (2.3, 0)), where r = x'Px / 10 is about 0.8: the level 0.65, whose
    {r <= 0.65} leaves the DOA, must not be certified."""
    from zubov_exp.certify import CertificationError, certify_formal

    system = zx.load_system("vdp")
    model = CompositeModel(_box_classifier(2.6), quadratic, 0.5)
    from zubov_exp.analysis import inside_curve

    pts = _grid(201)
    out = (model(pts) <= 0.65) & ~inside_curve(pts, system.limit_cycle())
    assert out.any()  # the claim would be false
    with pytest.raises(CertificationError):
        certify_formal(model, system, level=0.65, min_width=0.05, recheck=False)


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_composite_certified_set_lies_in_the_exact_doa(quadratic):
    """A classifier that wrongly says 'stable' beyond the limit cycle: the regressor's proof
    alone must cap the level, and the certified set holds no point of a dense grid outside
    the exact limit cycle; V_NN decreases along f there (finite differences)."""
    from zubov_exp.certify import certify_formal

    system = zx.load_system("vdp")
    model = CompositeModel(_box_classifier(2.6), quadratic, 0.5)
    cert = certify_formal(model, system, min_width=0.02, recheck=False, area_grid=201)
    assert cert.level > cert.c0 > 0
    assert_certified_set_holds_on_grid(model, quadratic, cert, system, n=401, min_inside=1000)
    assert 0 < cert.certified_fraction_of_doa < 1
