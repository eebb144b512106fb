"""LyZNet's two systems from equations (issue 24): the DOA's area inside a box that
``certified_fraction_of_doa`` divides by, the inflow boundary condition of the formal proof, and
the certify command line on a system from equations."""

from __future__ import annotations

import numpy as np
import pytest

import zubov_exp as zx
from zubov_exp.certify.formal import _doa_in_box, _shoelace, doa_area
from zubov_exp.systems import ExpressionSystem


def _disc():
    """The DOA is the open unit disc: r' = -r (1 - r^2) in polar form."""
    return ExpressionSystem(states=["x1", "x2"], name="disc",
                            f=["-x1*(1 - x1**2 - x2**2)", "-x2*(1 - x1**2 - x2**2)"],
                            equilibrium=[0, 0], region={"low": [-1.5, -1.5], "high": [1.5, 1.5]})


def test_doa_area_of_the_unit_disc_lies_within_its_stated_error():
    d = doa_area(_disc(), [-1.5, -1.5], [1.5, 1.5], 16, M=10.0)
    assert d["box_area"] == pytest.approx(9.0, rel=1e-12)
    assert d["area"] == pytest.approx(d["stable_fraction"] * 9.0, rel=1e-12)
    assert 0 < d["error"] == d["boundary_bound"]
    assert abs(d["area"] - np.pi) <= d["error"]
    assert abs(d["area_coarse"] - np.pi) <= d["boundary_bound_coarse"]
    assert d["coarse_difference"] == pytest.approx(abs(d["area"] - d["area_coarse"]), abs=1e-12)
    assert d["n"] == 16 and d["n_coarse"] == 8 and d["seconds"] > 0


def test_doa_area_refuses_bad_input():
    disc = _disc()
    with pytest.raises(ValueError, match=r"low < high, got low=\[1.0, -1.0\] high=\[-1.0, 1.0\]"):
        doa_area(disc, [1, -1], [-1, 1], 8)
    with pytest.raises(ValueError, match="n .cells per side. must be an integer >= 4, got 3"):
        doa_area(disc, [-1, -1], [1, 1], 3)
    three = ExpressionSystem(states=["a", "b", "c"], f=["-a", "-b", "-c"], equilibrium=[0, 0, 0],
                             region={"low": [-1, -1, -1], "high": [1, 1, 1]})
    with pytest.raises(ValueError, match="needs a 2-D box"):
        doa_area(three, [-1, -1, -1], [1, 1, 1], 8)
    with pytest.raises(ValueError, match="measures 2-D systems; 'disc3' has dimension 3"):
        three.name = "disc3"
        doa_area(three, [-1, -1], [1, 1], 8)


def test_fraction_denominator_is_the_limit_cycle_where_known_else_measured():
    """vdp's branch (a ``limit_cycle()``: its shoelace area, nothing measured) on a stand-in
    whose cycle is the unit square, and the measured branch on the disc."""
    lo, hi = np.array([-1.5, -1.5]), np.array([1.5, 1.5])
    disc = _disc()
    assert _doa_in_box(disc, lo, hi, 0, 16, 10.0) is None  # no fraction asked
    got = _doa_in_box(disc, lo, hi, 1201, 16, 10.0)
    assert got["area"] == got["measured"]["area"]
    assert abs(got["area"] - np.pi) <= got["measured"]["error"]
    disc.limit_cycle = lambda: np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    lc = _doa_in_box(disc, lo, hi, 1201, 16, 10.0)
    assert set(lc) == {"area"} and lc["area"] == pytest.approx(1.0, abs=1e-15)




def _fitted_bowl(system, low, high, seed: int = 0):
    """A 1 x 16 network fitted to |x|^2 / 4 on uniform states of the box (a Lyapunov function
    of ``f = -x`` whose sublevel sets reach the box's boundary)."""
    import torch

    from tests.test_certify import lbfgs_fit
    from zubov_exp.models.config import NetworkConfig
    from zubov_exp.models.io import ZubovModel
    from zubov_exp.models.network import ZubovNet

    torch.manual_seed(seed)
    net = ZubovNet(2, NetworkConfig(depth=1, width=16), list(low), list(high))
    x = torch.as_tensor(np.random.default_rng(seed).uniform(low, high, (300, 2)))
    y = (x ** 2).sum(1) / 4.0
    lbfgs_fit(net, x, y, max_iter=60)
    return ZubovModel(net, list(low), list(high), system=system.name, alpha=0.1, M=20.0)


def test_inflow_boxes_follow_the_sign_of_f_on_each_touched_face():
    from zubov_exp.certify.fields import field_for

    rot = ExpressionSystem(states=["x1", "x2"], f=["x2 - x1", "-x1 - x2"], equilibrium=[0, 0],
                           region={"low": [-1, -1], "high": [1, 1]}, name="rot")
    lo = np.array([[0.9, -0.5], [0.9, 0.1], [0.9, -0.1], [-0.1, -0.1], [0.9, -1.0]])
    hi = np.array([[1.0, -0.1], [1.0, 0.5], [1.0, 0.1], [0.1, 0.1], [1.0, -0.9]])
    from zubov_exp.certify.formal import inflow_boxes

    got = inflow_boxes(field_for(rot), lo, hi, np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    # x1 = 1: f1 = x2 - x1 < 0 on all of them; x2 = -1 (last box): f2 = -x1 - x2 = 1 - x1 > 0
    # is not proven where x1 reaches 1 (f2 = 0 there)
    assert got.tolist() == [True, True, True, True, False]


def test_inflow_lets_the_certified_set_reach_a_boundary_the_flow_enters():
    """f = -x on [-1, 1]^2: the flow enters the box everywhere, so with ``inflow`` the whole
    box is certified (Arb re-check included); without it the level stays below V_NN on the
    boundary."""
    from zubov_exp.certify import certify_formal

    sink = ExpressionSystem(states=["x1", "x2"], f=["-x1", "-x2"], equilibrium=[0, 0],
                            region={"low": [-1, -1], "high": [1, 1]}, name="sink")
    model = _fitted_bowl(sink, [-1.0, -1.0], [1.0, 1.0])
    edge = np.linspace(-1, 1, 201)
    boundary = np.concatenate([np.stack([edge, np.full_like(edge, s)], 1) for s in (-1, 1)]
                              + [np.stack([np.full_like(edge, s), edge], 1) for s in (-1, 1)])
    v_edge = float(model(boundary).min())
    kw = dict(initial=8, min_width=0.05, area_grid=0, c0=0.02)
    plain = certify_formal(model, sink, inflow=False, recheck=False, **kw)
    assert plain.level < v_edge and plain.boundary is None
    entered = certify_formal(model, sink, inflow=True, recheck=True, **kw)
    assert entered.boundary == "inflow" and entered.recheck["n_failed"] == 0
    assert entered.n_closed["boundary_inflow"] > 0
    assert entered.level > float(model(boundary).max()) > v_edge + 0.1


def test_certify_rebuilds_a_system_from_equations_with_its_trained_parameters(tmp_path):
    """The certify command line passes a model's trained system config back to load_system:
    for a system from equations that config has a ``name`` key, which must not collide with
    load_system's own first argument."""
    from omegaconf import OmegaConf

    from zubov_exp.certify.__main__ import system_params
    from zubov_exp.systems.registry import system_config

    cfg = OmegaConf.to_container(system_config("two_machine"))
    cfg["params"] = {"damping": 0.25}
    OmegaConf.save({"system": cfg}, tmp_path / "config.yaml")
    params = system_params(tmp_path, "two_machine", [])
    assert params["name"] == "two_machine"
    system = zx.load_system("two_machine", **params)
    assert system.name == "two_machine"
    # the trained damping, not the config's 0.5: f2(0, 1) = -damping * x2
    assert system.f(np.array([[0.0, 1.0]]))[0, 1] == pytest.approx(-0.25, abs=1e-12)


@pytest.mark.slow  # ~20 s on the 2 cores: make test-slow
def test_vdp_mu3_doa_area_on_a_grid_matches_its_limit_cycle():
    """The grid method on vdp_mu3 (an expression system, no limit cycle known to it) against the
    area inside the built-in vdp's limit cycle at mu = 3, the exact DOA, inside the box."""
    from zubov_exp.systems.vdp import ReversedVanDerPol

    system = zx.load_system("vdp_mu3")
    d = doa_area(system, system.region.low, system.region.high, 134, M=200.0, coarse=False)
    lc = ReversedVanDerPol(mu=3.0).limit_cycle()
    assert np.all(np.abs(lc) < [3.0, 6.0])  # the whole DOA lies inside the box
    assert abs(_shoelace(lc) - d["area"]) <= d["error"], (_shoelace(lc), d)
