"""Certified level sets: interval enclosures against dense grids, the formal branch and bound
on a network with a known answer, the Arb re-check, and the statistical certificate's bound
against an independent computation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

import zubov_exp as zx
from zubov_exp.certify import interval as ia
from zubov_exp.certify.bounds import TanhMLP, lie_derivative
from zubov_exp.certify.fields import VanDerPolField
from zubov_exp.models.config import NetworkConfig
from zubov_exp.models.io import ZubovModel
from zubov_exp.models.network import ZubovNet

flint = pytest.importorskip("flint")


def _random_model(depth=2, width=12, seed=0, scale=1.0):
    torch.manual_seed(seed)
    net = ZubovNet(2, NetworkConfig(depth=depth, width=width), [-3.0, -3.0], [3.0, 3.0])
    with torch.no_grad():
        for p in net.parameters():
            p.mul_(scale)
    return ZubovModel(net, [-3.0, -3.0], [3.0, 3.0], system="vdp", alpha=0.1, M=200.0)


def _grad_fd(model, x, h=1e-6):
    """Central differences of the network (independent of the interval code)."""
    g = np.zeros_like(x)
    for d in range(2):
        e = np.zeros(2)
        e[d] = h
        g[:, d] = (model(x + e) - model(x - e)) / (2 * h)
    return g


# ---- interval arithmetic -------------------------------------------------------------------

def test_interval_ops_enclose_exact_rational_results():
    from fractions import Fraction

    rng = np.random.default_rng(1)
    a_lo, b_lo = rng.normal(size=200), rng.normal(size=200)
    a = (a_lo, a_lo + rng.uniform(0, 1, 200))
    b = (b_lo, b_lo + rng.uniform(0, 1, 200))
    for op, fop in ((ia.add, lambda x, y: x + y), (ia.sub, lambda x, y: x - y),
                    (ia.mul, lambda x, y: x * y)):
        lo, hi = op(a, b)
        for i in range(0, 200, 7):
            for x in (a[0][i], a[1][i]):
                for y in (b[0][i], b[1][i]):
                    exact = fop(Fraction(x), Fraction(y))
                    assert Fraction(lo[i]) <= exact <= Fraction(hi[i])


def test_matvec_encloses_exact_product():
    from fractions import Fraction

    rng = np.random.default_rng(2)
    W = rng.normal(size=(5, 30))
    x = rng.normal(size=(4, 30))
    lo, hi = ia.matvec(W, (x, x.copy()), b=rng.normal(size=5))
    b = rng.normal(size=5)  # a different bias: recompute with the one used
    rng = np.random.default_rng(2)
    W = rng.normal(size=(5, 30))
    x = rng.normal(size=(4, 30))
    b = rng.normal(size=5)
    for i in range(4):
        for r in range(5):
            exact = sum(Fraction(W[r, k]) * Fraction(x[i, k]) for k in range(30)) + Fraction(b[r])
            assert Fraction(lo[i, r]) <= exact <= Fraction(hi[i, r])
            assert hi[i, r] - lo[i, r] < 1e-12


def test_tanh_and_derivative_enclosures_hold_on_dense_points():
    z = np.linspace(-6, 6, 401)
    a = (z[:-1], z[1:])
    t = ia.tanh(a)
    d = ia.dtanh(a, t)
    for s in np.linspace(0, 1, 11):
        p = a[0] + s * (a[1] - a[0])
        assert np.all(ia.contains(t, np.tanh(p)))
        assert np.all(ia.contains(d, 1 / np.cosh(p) ** 2))


def _arb_points():
    """Float64 points for the libm-free enclosures: random over several scales, the reduction
    steps' neighbourhoods (multiples of pi / 4, ln 2), signed zeros, tiny and huge values."""
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.uniform(-40, 40, 600), rng.uniform(-1, 1, 300) * 1e-3,
                        np.pi / 4 * np.arange(-12, 13), math.log(2) * np.arange(-30, 31) / 2,
                        [0.0, -0.0, 1e-300, -1e-300, 5e-324, 20.0, 400.0, -800.0, 1e5, -3e5]])
    return np.nextafter(x, rng.choice([-np.inf, np.inf], x.size))  # off the round numbers


def test_libm_free_tanh_sin_cos_enclose_arb_at_200_bits():
    """``interval.tanh_point`` / ``sin_cos_point`` / ``exp_neg_point`` contain Arb's values
    (200 bits, far tighter than float64) at every point, are at most ~1e-13 wide, and the
    reduction constants' tails bracket ln 2 - LN2_HI and pi / 2 - PIO2_HI."""
    flint.ctx.prec, prec = 200, flint.ctx.prec
    try:
        arb = flint.arb
        lo, hi = ia.LN2_LO
        assert arb(lo) < arb.const_log2() - ia.LN2_HI < arb(hi)
        lo, hi = ia.PIO2_LO
        assert arb(lo) < arb.pi() / 2 - ia.PIO2_HI < arb(hi)
        x = _arb_points()
        T = ia.tanh_point(x)
        (S, C) = ia.sin_cos_point(x)
        E = ia.exp_neg_point(-np.abs(x))
        for i, v in enumerate(x.tolist()):
            t = arb(v).tanh()
            # a ball around +-1 may poke past it; tanh itself never reaches +-1
            assert T[0][i] <= t.lower() or T[0][i] == -1.0
            assert t.upper() <= T[1][i] or T[1][i] == 1.0
            assert T[1][i] - T[0][i] < 1e-13
            e = arb(-abs(v)).exp()
            assert E[0][i] <= e.lower() and e.upper() <= E[1][i]
            for got, ref in ((S, arb(v).sin()), (C, arb(v).cos())):
                assert got[0][i] <= ref.lower() or got[0][i] == -1.0  # |sin|, |cos| <= 1
                assert ref.upper() <= got[1][i] or got[1][i] == 1.0
                if abs(v) < 2.0 ** 19:
                    assert got[1][i] - got[0][i] < 1e-13
    finally:
        flint.ctx.prec = prec
    # as intervals: ia.sin / ia.cos on boxes hold the dense points' values, ia.tanh is monotone
    z = np.linspace(-7, 7, 301)
    a = (z[:-1], z[1:])
    for fn, ref in ((ia.sin, np.sin), (ia.cos, np.cos), (ia.tanh, np.tanh)):
        b = fn(a)
        for s in np.linspace(0, 1, 11):
            assert np.all(ia.contains(b, ref(a[0] + s * (a[1] - a[0]))))


# ---- network enclosures against dense grids --------------------------------------------------

def assert_encloses_dense_grid(model, lo, hi, V, G, D):
    """On a 9 x 9 grid of points in every box: the value in ``V``, the central-difference
    gradient in ``G`` and the Lie derivative along vdp's f in ``D`` (tolerances: the
    finite-difference error). Also used by test_certify_composite."""
    f = zx.load_system("vdp").f
    s = np.linspace(0, 1, 9)
    for a in s:
        for b in s:
            x = lo + np.stack([a * (hi[:, 0] - lo[:, 0]), b * (hi[:, 1] - lo[:, 1])], 1)
            v = model(x)
            g = _grad_fd(model, x)
            assert np.all((V[0] <= v) & (v <= V[1]))
            tol = 1e-6  # finite-difference error
            assert np.all((G[0] - tol <= g) & (g <= G[1] + tol))
            dv = (g * f(x)).sum(1)
            assert np.all((D[0] - 1e-5 <= dv) & (dv <= D[1] + 1e-5))


def random_boxes(width: float, scale: float = 1.0):
    """A random 3 x 16 network (``_random_model``, weights times ``scale``), its ``TanhMLP``,
    the vdp field and 60 random boxes of side ``width`` in [-3, 3]^2: ``(model, net, fld, lo, hi)``."""
    model = _random_model(depth=3, width=16, seed=3, scale=scale)
    lo = np.random.default_rng(4).uniform(-3, 3 - width, (60, 2))
    return model, TanhMLP.from_model(model), VanDerPolField(zx.load_system("vdp")), lo, lo + width


@pytest.mark.parametrize("width", [0.3, 0.02])
def test_network_value_gradient_and_lie_derivative_enclose_dense_grid(width):
    model, net, fld, lo, hi = random_boxes(width)
    (V_lo, V_hi), G = net.enclose(lo, hi)
    D = lie_derivative(G, fld.interval(lo, hi))
    assert_encloses_dense_grid(model, lo, hi, (V_lo, V_hi), G, D)
    # the enclosures are useful, not just sound: small boxes give narrow value bounds
    if width < 0.1:
        assert np.median(V_hi - V_lo) < 0.2


def test_plain_value_matches_the_torch_network():
    model = _random_model()
    x = np.random.default_rng(5).uniform(-3, 3, (500, 2))
    np.testing.assert_allclose(TanhMLP.from_model(model).value(x), model(x), rtol=0, atol=1e-13)


def test_vdp_field_encloses_f():
    system = zx.load_system("vdp")
    fld = VanDerPolField(system)
    rng = np.random.default_rng(6)
    lo = rng.uniform(-3, 2.5, (100, 2))
    hi = lo + 0.5
    F = fld.interval(lo, hi)
    for a in np.linspace(0, 1, 6):
        for b in np.linspace(0, 1, 6):
            x = lo + np.array([a, b]) * 0.5
            f = system.f(x)
            assert np.all((F[0] <= f) & (f <= F[1]))


def test_quadratic_region_decreases_on_dense_points():
    """d/dt x'Px < 0 on Omega, checked pointwise with the exact f (independent of the bound)."""
    system = zx.load_system("vdp")
    reg = VanDerPolField(system).quadratic_region()
    w, U = np.linalg.eigh(reg.P)
    rng = np.random.default_rng(7)
    u = rng.normal(size=(20000, 2))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    x = (u * np.sqrt(rng.uniform(0, 1, (20000, 1))) * np.sqrt(reg.r / w)) @ U.T
    assert np.all(np.einsum("ni,ij,nj->n", x, reg.P, x) <= reg.r * (1 + 1e-12))
    dq = 2 * np.einsum("ni,ij,nj->n", x, reg.P, system.f(x))
    assert np.all(dq < 0)
    assert reg.r > 0.1  # a region of useful size, not a degenerate one


# ---- formal certificate ---------------------------------------------------------------------

def lbfgs_fit(net, x, y, max_iter: int) -> None:
    """Fit ``net`` to ``y`` on ``x`` by least squares: one L-BFGS step of ``max_iter``
    iterations with a strong-Wolfe line search."""
    opt = torch.optim.LBFGS(net.parameters(), max_iter=max_iter, line_search_fn="strong_wolfe")

    def closure():
        opt.zero_grad()
        loss = ((net(x) - y) ** 2).mean()
        loss.backward()
        return loss

    opt.step(closure)


def fitted_quadratic(n_points: int = 4000, max_iter: int = 500):
    """A 1 x 16 network fitted to x'Px / 10 (P: a Lyapunov function of the linearisation) on
    ``n_points`` uniform states of [-3, 3]^2 (also the regressor of test_certify_composite's toy
    composite)."""
    system = zx.load_system("vdp")
    P = VanDerPolField(system).quadratic_region().P
    torch.manual_seed(0)
    net = ZubovNet(2, NetworkConfig(depth=1, width=16), [-3.0, -3.0], [3.0, 3.0])
    x = torch.as_tensor(np.random.default_rng(8).uniform(-3, 3, (n_points, 2)))
    y = torch.einsum("ni,ij,nj->n", x, torch.as_tensor(P), x) / 10.0
    lbfgs_fit(net, x, y, max_iter)
    return ZubovModel(net, [-3.0, -3.0], [3.0, 3.0], system="vdp", alpha=0.1, M=200.0)


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_formal_certificate_set_lies_in_the_doa():
    """The certified set of a network fitted to a quadratic Lyapunov function lies inside the
    exact DOA (the limit cycle, computed independently) and V_NN decreases along f there
    (checked pointwise with finite differences)."""
    from zubov_exp.certify import certify_formal

    system = zx.load_system("vdp")
    model = fitted_quadratic()
    cert = certify_formal(model, system, min_width=0.05, recheck=False, area_grid=201)
    assert cert.level > cert.c0 > 0
    assert 0 < cert.certified_fraction_of_doa < 1
    assert_certified_set_holds_on_grid(model, model, cert, system, n=301, min_inside=100)


def assert_certified_set_holds_on_grid(model, lyapunov, cert, system, n: int, min_inside: int):
    """On an n x n grid of [-3, 3]^2: more than ``min_inside`` points have ``model <= level``, all
    of them lie inside the exact limit cycle, and ``lyapunov`` (the function the proof is about:
    the model itself, or a composite's regressor) decreases along f on ``c0 <= model <= level``
    (central differences)."""
    from zubov_exp.analysis import inside_curve

    g = np.linspace(-3, 3, n)
    X, Y = np.meshgrid(g, g)
    pts = np.stack([X.ravel(), Y.ravel()], 1)
    v = model(pts)
    inside = v <= cert.level
    assert inside.sum() > min_inside
    assert inside_curve(pts[inside], system.limit_cycle()).all()
    ring = inside & (v >= cert.c0)
    dv = (_grad_fd(lyapunov, pts[ring]) * system.f(pts[ring])).sum(1)
    assert np.all(dv < 0)


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_arb_recheck_confirms_closing_boxes_and_rejects_a_false_one():
    from zubov_exp.certify.recheck import recheck_boxes

    system = zx.load_system("vdp")
    model = fitted_quadratic()
    net = TanhMLP.from_model(model)
    fld = VanDerPolField(system)
    reg = fld.quadratic_region()
    # boxes on a ring where the float bounds prove decrease
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    lo = np.stack([1.0 * np.cos(t), 1.0 * np.sin(t)], 1) - 0.01
    hi = lo + 0.02
    (V_lo, _), G = net.enclose(lo, hi)
    D = lie_derivative(G, fld.interval(lo, hi))
    keep = D[1] < 0
    assert keep.sum() > 10
    c0, c = 0.01, 0.5
    R = (np.array([-3.0, -3.0]), np.array([3.0, 3.0]))
    ok = recheck_boxes(net, fld, reg, [(lo[keep], hi[keep], keep[keep])], c0, c, *R)
    assert ok["n_failed"] == 0 and ok["n_checked"] >= keep.sum()
    # a box at the origin is neither decreasing nor excused at c0 = 0 (V_hi >= 0): it fails
    bad = recheck_boxes(net, fld, reg, [(np.array([[-0.01, -0.01]]), np.array([[0.01, 0.01]]),
                                         np.array([False]))], 0.0, c, *R, max_split=1)
    assert bad["n_failed"] > 0


def _quadratic_bowl(scale: float = 0.5):
    """A 1 x 4 network ``g(a_1 . x) + g(a_2 . x)`` with the bowl ``g`` of :func:`_bowl` and
    ``a_k`` the rows of ``scale * L'`` (``P = L L'``, vdp's quadratic region): ``V_NN`` ~
    ``kappa x'Px`` near 0, a Lyapunov function there, built without fitting."""
    P = VanDerPolField(zx.load_system("vdp")).quadratic_region().P
    W = np.repeat(3.0 * scale * np.linalg.cholesky(P).T, 2, axis=0)  # features are x / 3
    net = ZubovNet(2, NetworkConfig(depth=1, width=4), [-3.0, -3.0], [3.0, 3.0])
    with torch.no_grad():
        net.hidden[0].weight.copy_(torch.tensor(W))
        net.hidden[0].bias.copy_(torch.tensor([1.0, -1.0, 1.0, -1.0]))
        net.out.weight.copy_(torch.tensor([[-1.0, 1.0, -1.0, 1.0]]))
        net.out.bias.copy_(torch.tensor([4 * math.tanh(1.0)]))
    return ZubovModel(net, [-3.0, -3.0], [3.0, 3.0], system="vdp", alpha=0.1, M=200.0)


def test_formal_certificate_with_the_affine_enclosure():
    """``enclosure="affine"`` on a single network: V_NN decreases along f on its set outside
    ``{V_NN < c0}`` (finite differences, independent of the enclosures); it reaches at
    least the interval run's level (up to rounding), records the re-check as skipped and the
    box that caps the level, where grad V_NN . f >= 0 is not excluded by the float bounds."""
    from zubov_exp.certify import certify_formal

    system, model = zx.load_system("vdp"), _quadratic_bowl()
    kw = dict(min_width=0.05, area_grid=0)
    ref = certify_formal(model, system, recheck=False, **kw)
    cert = certify_formal(model, system, recheck=True, enclosure="affine", **kw)
    assert cert.level > cert.c0 > 0
    assert cert.level >= ref.level * (1 - 1e-12)
    g = np.linspace(-3, 3, 121)  # V_NN decreases on {c0 <= V_NN <= level} (the exact DOA's
    pts = np.stack([a.ravel() for a in np.meshgrid(g, g)], 1)  # check: the slow test above)
    v = model(pts)
    ring = (v >= cert.c0) & (v <= cert.level)
    assert ring.sum() > 100
    assert np.all((_grad_fd(model, pts[ring]) * system.f(pts[ring])).sum(1) < 0)
    d = cert.to_dict()
    assert d["enclosure"] == "affine" and ref.to_dict()["enclosure"] == "interval"
    assert d["recheck"]["skipped"] and d["recheck"]["n_closed_boxes"] > 0
    cap = d["level_capped_by"]
    assert cap["V_lo"] >= cert.level and cap["D_hi"] >= 0
    assert np.all(np.array(cap["box_high"]) - np.array(cap["box_low"]) <= 0.05)
    with pytest.raises(ValueError, match="enclosure"):
        certify_formal(model, system, enclosure="taylor")


def test_formal_certificate_fails_clearly():
    """No certificate, but a one-line reason: an unreachable level (the bowl below is only
    non-increasing along f on the x1 axis), a budget too small, a wrong dimension."""
    from zubov_exp.certify import CertificationError, certify_formal

    system = zx.load_system("vdp")
    bowl = _bowl()
    with pytest.raises(CertificationError, match="could not prove level 0.5"):
        certify_formal(bowl, system, level=0.5, min_width=0.01, recheck=False)
    with pytest.raises(CertificationError, match="budget"):
        certify_formal(bowl, system, max_boxes=10, recheck=False)
    with pytest.raises(ValueError, match="dimension"):
        certify_formal(bowl, zx.load_system("ne39"))
    with pytest.raises(ValueError, match="level"):
        certify_formal(bowl, system, level=1.5)


def _bowl():
    """V = 4 tanh(1) - tanh(x1 + 1) + tanh(x1 - 1) - tanh(x2 + 1) + tanh(x2 - 1): 0 at the
    origin, increasing in |x1| and |x2|; along vdp's f its derivative vanishes on x2 = 0."""
    net = ZubovNet(2, NetworkConfig(depth=1, width=4), [-3.0, -3.0], [3.0, 3.0])
    with torch.no_grad():
        # features are x / 3; weights 3 undo that
        net.hidden[0].weight.copy_(torch.tensor([[3.0, 0], [3.0, 0], [0, 3.0], [0, 3.0]]))
        net.hidden[0].bias.copy_(torch.tensor([1.0, -1.0, 1.0, -1.0]))
        net.out.weight.copy_(torch.tensor([[-1.0, 1.0, -1.0, 1.0]]))
        net.out.bias.copy_(torch.tensor([4 * math.tanh(1.0)]))
    return ZubovModel(net, [-3.0, -3.0], [3.0, 3.0], system="vdp", alpha=0.1, M=200.0)


# ---- statistical certificate ----------------------------------------------------------------

class _Cubic(zx.System):
    """x' = -x + x^3 on [-2, 2]: the DOA of 0 is exactly (-1, 1)."""

    name = "cubic"

    def __init__(self):
        super().__init__(["x"], np.zeros(1), zx.Box(np.array([-2.0]), np.array([2.0])))

    def f(self, x):
        return -x + x ** 3


class _AbsModel:
    """V_NN(x) = |x| / 2, so {V_NN <= c} = [-2c, 2c]; unstable exactly where c > 1/2."""

    dim, M, alpha = 1, 200.0, 0.1

    def __call__(self, x):
        return np.abs(np.asarray(x)[:, 0]) / 2


def test_cp_bound_with_no_failures_is_one_minus_alpha_root():
    from zubov_exp.certify.statistical import cp_upper, n_needed

    for n in (10, 299, 1000, 12345):
        assert cp_upper(0, n) == pytest.approx(1 - 0.05 ** (1 / n), rel=1e-10)
    assert n_needed(0.01) == 299  # 1 - 0.05^(1/299) = 0.00997 <= 0.01 < 1 - 0.05^(1/298)
    assert 1 - 0.05 ** (1 / 298) > 0.01 >= 1 - 0.05 ** (1 / 299)


def test_cp_bound_matches_scipy_binomtest_exact_interval():
    from scipy.stats import binomtest

    from zubov_exp.certify.statistical import cp_upper

    for k, m in ((1, 50), (3, 1000), (17, 400), (0, 7)):
        # a two-sided 90 % exact (Clopper-Pearson) interval has the one-sided 95 % upper end
        ref = binomtest(k, m).proportion_ci(confidence_level=0.90, method="exact").high
        assert cp_upper(k, m) == pytest.approx(ref, rel=1e-9)


def _exact_labels(x):
    return np.abs(x[:, 0]) >= 1


@pytest.mark.parametrize("labels", [
    pytest.param(None, marks=pytest.mark.slow, id="algorithm1"),
    pytest.param(_exact_labels, id="exact")])
def test_statistical_certificate_on_a_system_with_known_doa(labels):
    """On the cubic (labels by Algorithm 1 or exact), the level found equals a brute-force
    scan with scipy's exact binomial interval and the exact labels."""
    from scipy.stats import binomtest

    from zubov_exp.certify import certify_statistical

    system, model = _Cubic(), _AbsModel()
    cert = certify_statistical(model, system, 1500, epsilon=0.01, seed=5, labels=labels)
    from zubov_exp.samplers import sample_box

    x = sample_box(system.region, 1500, kind="uniform", seed=5)
    v, unstable = np.abs(x[:, 0]) / 2, np.abs(x[:, 0]) >= 1  # exact labels
    best = None
    for c in np.sort(v[(v >= 0.5) & (v <= 0.7)]):  # all stable below 0.5 (|x| < 1)
        sel = v <= c
        k, m = int(unstable[sel].sum()), int(sel.sum())
        hi = 1.0 if k == m else binomtest(k, m).proportion_ci(0.90, method="exact").high
        if hi <= 0.01:
            best = c
    assert cert.level == pytest.approx(best)
    assert binomtest(int(unstable[v <= 0.7].sum()), int((v <= 0.7).sum())).proportion_ci(
        0.90, method="exact").high > 0.01 * 1.5  # and far above 0.7 nothing qualifies
    assert cert.level > 0.5  # some unstable samples fit under the bound
    assert cert.n_unstable_below >= 1 and cert.bound <= 0.01
    assert cert.fraction_of_stable == 1.0
    assert cert.fraction_of_region == pytest.approx(np.mean(v <= best))
    # the model's own verdict V_NN < 0.99 on the same samples: |x| < 1.98 called stable
    called, stable = np.abs(x[:, 0]) < 1.98, ~unstable
    assert cert.verdict["fp"] == int((called & unstable).sum()) > 0
    assert cert.verdict["fn"] == 0 and cert.verdict["tp"] == int(stable.sum())
    assert cert.verdict["false_stable_rate"] == pytest.approx((called & unstable).sum() / unstable.sum())


def test_command_line_certifies_against_the_system_the_model_was_trained_on(tmp_path):
    """``--system ne39`` takes D, equilibrium and stability from the model's config.yaml
    (so a no-slip model is certified on no-slip labels); ``--system-param`` overrides them."""
    from zubov_exp.certify.__main__ import main, system_params

    (tmp_path / "config.yaml").write_text(
        "system:\n  _target_: zubov_exp.systems.ne39.NE39\n  D: 50.0\n  equilibrium: powerflow\n"
        "  stability: no_slip\nname: x\n")
    assert system_params(tmp_path, "ne39", []) == {"D": 50.0, "equilibrium": "powerflow",
                                                   "stability": "no_slip"}
    got = system_params(tmp_path, "ne39", ["stability=resync", "D=[1, 2]"])
    assert got["stability"] == "resync" and got["D"] == [1, 2]
    assert system_params(tmp_path, "vdp", ["mu=2"]) == {"mu": 2}  # another system: not the model's
    with pytest.raises(ValueError, match="KEY=VALUE"):
        system_params(tmp_path, "ne39", ["stability"])
    with pytest.raises(ValueError, match="unknown system"):
        system_params(tmp_path, "ne40", [])
    out = tmp_path / "c.json"
    assert main(["--model", "models/vdp", "--system", "vdp", "--kind", "statistical",
                 "--system-param", "nu=2", "--out", str(out)]) == 2  # unknown parameter
    assert not out.exists()


def test_small_profile_floor_of_the_box_width(monkeypatch):
    """The small profile's smallest box side: profile.CERTIFY_MIN_WIDTH, half of it for the
    affine enclosure (two_machine's small proof needs it); a larger given width is kept."""
    import argparse

    from zubov_exp import profile
    from zubov_exp.certify.__main__ import small_profile

    monkeypatch.setenv(profile.ENV, "small")
    got = {}
    for enc, given in (("interval", 5e-4), ("affine", 5e-4), ("affine", 0.5)):
        args = argparse.Namespace(n=20000, min_width=given, out="paper_figures/x.json",
                                  figure=None, attach=False, enclosure=enc, model="m")
        small_profile(args)
        got[enc, given] = args.min_width
    assert got["interval", 5e-4] == profile.CERTIFY_MIN_WIDTH
    assert got["affine", 5e-4] == 0.5 * profile.CERTIFY_MIN_WIDTH
    assert got["affine", 0.5] == 0.5


def test_statistical_certificate_rejects_bad_input():
    from zubov_exp.certify import certify_statistical

    system, model = _Cubic(), _AbsModel()
    with pytest.raises(ValueError, match="dimension"):
        certify_statistical(model, zx.load_system("vdp"), 1000)
    for eps in (0.0, 1.0, -0.1, 2):
        with pytest.raises(ValueError, match="epsilon"):
            certify_statistical(model, system, 1000, epsilon=eps)
    with pytest.raises(ValueError, match="n >= 299"):
        certify_statistical(model, system, 298, epsilon=0.01)
