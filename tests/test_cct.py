"""Post-fault NE39 systems (COI-relative, rotating frame) and critical clearing times."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import zubov_exp as zx
from zubov_exp.solvers import Status
from zubov_exp.systems.ne39 import swing_params, swing_rhs
from zubov_exp.systems.ne39_fault import find_branch, simulate_fault, switched_admittance
from zubov_exp.transient import PostFaultNE39, no_slip_verdict, post_fault_system
from zubov_exp.transient.cct import two_level_grid

TRIPS = [(16, 17), (21, 22)]
SIX_TRIPS = [(16, (16, 17)), (4, (4, 14)), (21, (21, 22)), (26, (26, 29)), (15, (15, 16)),
             (2, (2, 3))]


@pytest.fixture(scope="module")
def ne39():
    return zx.load_system("ne39")


@pytest.fixture(scope="module", params=TRIPS, ids=lambda l: f"trip{l[0]}-{l[1]}")
def post(ne39, request):
    return post_fault_system(ne39, request.param, stability="no_slip")


def absolute_params(ne39, line):
    """The tripped network in the non-rotating frame, built from the pieces: fixed Pm."""
    Y = switched_admittance(None, find_branch(ne39, line))
    return swing_params(ne39.E, ne39.Pm, ne39.H, ne39.D, Y.real, Y.imag)


def integrate(p, x0, t0, t1):
    sol = solve_ivp(lambda _t, y: swing_rhs(y, p), (t0, t1), x0, method="DOP853",
                    rtol=1e-11, atol=1e-11)
    assert sol.success
    return sol.y[:, -1]


def test_post_fault_equilibrium_is_a_fixed_point_in_the_rotating_frame(post):
    assert isinstance(post, PostFaultNE39) and post.stability == "no_slip"
    F = post.f(post.equilibrium[None])[0]
    assert np.abs(F).max() < 1e-10
    assert abs(post.freq_offset) > 1e-3  # the trip leaves a steady frequency offset


def test_absolute_system_drifts_at_the_offset(ne39, post):
    """In the non-rotating frame (fixed Pm, the tripped network) the point is no fixed
    point: its trajectory is the equilibrium rotating at freq_offset."""
    p = absolute_params(ne39, post.tripped_line)
    x_abs = post.to_absolute(post.equilibrium, 0.0)
    F = swing_rhs(x_abs, p)
    np.testing.assert_allclose(F[1::2], post.freq_offset, rtol=1e-12)  # delta' = Delta
    assert np.abs(F[0::2]).max() < 1e-9
    np.testing.assert_allclose(integrate(p, x_abs, 0.0, 5.0), post.to_absolute(post.equilibrium, 5.0),
                               atol=1e-8)


def test_coi_of_the_post_fault_equilibrium_is_the_pre_fault_one(ne39, post):
    w = ne39.H / ne39.H.sum()
    assert abs(w @ post.delta0 - w @ ne39.delta0) < 1e-12
    assert np.abs(post.delta0 - ne39.delta0).max() > 1e-3  # but the angles moved


def test_jacobian_stable_apart_from_the_shift(post):
    ev, vec = np.linalg.eig(post.jacobian(post.equilibrium))
    order = np.argsort(-ev.real)
    assert abs(ev[order[0]]) < 1e-8
    v = np.real(vec[:, order[0]])
    v /= v[1]
    np.testing.assert_allclose(v[1::2], 1.0, atol=1e-8)  # the common angle shift
    np.testing.assert_allclose(v[0::2], 0.0, atol=1e-8)
    assert ev[order[1:]].real.max() < -0.1


def test_mapping_commutes_with_the_flow(ne39, post):
    """x_f(t_c) mapped into the rotating frame and flown there = flown in the absolute
    frame and mapped afterwards."""
    tc, T = 0.1, 3.0
    x_abs = simulate_fault(ne39, post.tripped_line[0], tc)
    end_abs = integrate(absolute_params(ne39, post.tripped_line), x_abs, tc, tc + T)
    end_rel = integrate(post.params_for(x_abs), post.from_absolute(x_abs, tc), 0.0, T)
    np.testing.assert_allclose(post.from_absolute(end_abs, tc + T), end_rel, atol=1e-7)
    np.testing.assert_allclose(post.to_absolute(post.from_absolute(x_abs, tc), tc), x_abs,
                               atol=1e-13)
    batch = np.stack([x_abs, x_abs])
    np.testing.assert_allclose(post.from_absolute(batch, np.array([tc, tc])),
                               np.stack([post.from_absolute(x_abs, tc)] * 2))


def test_algorithm1_converges_near_the_relative_equilibrium(post):
    rng = np.random.default_rng(1)
    x = post.equilibrium + rng.uniform(-0.05, 0.05, (6, post.dim))
    x[3:, 1::2] += 1.0  # a common shift changes nothing
    res = zx.zubov_values(post, x, M=250.0, alpha=0.08)
    assert np.all(res.status == Status.CONVERGED), res.summary()
    assert np.all(res.V < 0.5)
    # a 2 pi copy of the equilibrium (machines 1-9 one pole ahead of machine 10) is not it
    copy = post.equilibrium.copy()
    copy[1:18:2] += 2 * np.pi
    res = zx.zubov_values(post, copy[None], M=250.0, alpha=0.08)
    assert res.status[0] != Status.CONVERGED and res.V[0] == 1.0


def test_no_trip_post_fault_is_the_system(ne39):
    assert post_fault_system(ne39) is ne39
    ns = post_fault_system(ne39, stability="no_slip")
    assert ns.stability == "no_slip" and np.array_equal(ns.equilibrium, ne39.equilibrium)


def test_verdicts_against_raw_runs(ne39):
    """The time-domain CCT's bracket, checked without the verdict code: from the stable end
    the angle differences return to the equilibrium's; from the unstable end some pair
    drifts by more than pi."""
    res = zx.critical_clearing_time(ne39, 16, tol=4e-3, t_range=(0.2, 0.4), n_grid=4)
    assert res.status == "ok" and res.bracket[1] - res.bracket[0] <= 4e-3
    p = ne39.params_for(ne39.equilibrium)

    def diff_path(tc):
        sol = solve_ivp(lambda _t, y: swing_rhs(y, p), (0, 40), simulate_fault(ne39, 16, tc),
                        method="DOP853", rtol=1e-10, atol=1e-10, t_eval=np.linspace(0, 40, 2001))
        d = sol.y[1::2].T - ne39.delta0
        return d - d[:, :1]

    stable, unstable = diff_path(res.bracket[0]), diff_path(res.bracket[1])
    assert np.abs(stable[-1]).max() < 1e-4 and np.abs(stable).max() < np.pi
    assert np.abs(unstable).max() > np.pi


def test_group_slip_the_coi_test_misses_is_unstable(ne39):
    """Bus 16 cleared at 0.3 s: machines 1-9 slip a pole together against machine 10
    (H = 500 s); no COI-relative angle drifts 2 pi, the trajectory settles on a 2 pi copy."""
    x = simulate_fault(ne39, 16, 0.3)
    v = no_slip_verdict(ne39, x)
    assert (v.verdict, v.reason) == ("unstable", "resynchronised")
    p = ne39.params_for(x)
    end = integrate(p, x, 0.0, 60.0)
    d = end[1::2] - ne39.delta0
    np.testing.assert_allclose(d[:9] - d[9], 2 * np.pi, atol=1e-3)


def test_zubov_matches_time_domain_with_a_trip(ne39):
    kw = dict(tol=2e-3, t_range=(0.15, 0.4))
    td = zx.critical_clearing_time(ne39, 16, (16, 17), **kw)
    zb = zx.critical_clearing_time(ne39, 16, (16, 17), method="zubov", **kw)
    assert td.status == zb.status == "ok"
    assert abs(zb.cct - td.cct) <= 3e-3, (td.bracket, zb.bracket)
    n = two_level_grid(0.15, 0.4, 2e-3)
    assert zb.n_calls == len(zb.details["levels"]) == 2 and zb.n_runs == 2 * n
    assert td.n_runs == len(td.details["runs"])
    json.dumps(td.to_dict()), json.dumps(zb.to_dict())


@pytest.mark.parametrize("lo, hi, tol", [(0.01, 2.0, 1e-3), (0.1, 0.2, 1e-3), (0.0, 1.0, 0.3)])
def test_two_level_grid_reaches_tol(lo, hi, tol):
    n = two_level_grid(lo, hi, tol)
    assert (hi - lo) / (n - 1) / (n + 1) <= tol  # level 0 spacing, then n inside a bracket
    m = n - 1  # one point fewer would need a third level somewhere
    assert (hi - lo) / (m - 1) / (m + 1) > tol or m < 2


def test_nn_bracket_is_the_models_verdict(ne39):
    # a model whose region holds the fault-on states (that of models/ne39, the box R, does
    # not from t_c = 0.05 s on: every clearing would be unstable there)
    model = zx.load_model("models/ne39_transient")
    res = zx.critical_clearing_time(ne39, 31, method="nn", model=model, tol=1e-3,
                                    t_range=(0.05, 1.0))
    assert res.status == "ok" and res.bracket[1] - res.bracket[0] <= 1e-3
    a, b = (simulate_fault(ne39, 31, t) for t in res.bracket)
    assert model.predict_doa(a[None])[0] and not model.predict_doa(b[None])[0]
    json.dumps(res.to_dict())


def test_status_outside_the_range(ne39):
    res = zx.critical_clearing_time(ne39, 16, t_range=(0.6, 1.0), tol=0.01)
    assert res.status == "unstable_at_start" and np.isnan(res.cct)
    res = zx.critical_clearing_time(ne39, 16, t_range=(0.01, 0.05), tol=0.01, n_grid=2)
    assert res.status == "stable_at_end" and np.isnan(res.cct)


@pytest.mark.parametrize("kwargs, match", [
    ({"fault_bus": 40}, "bus must be one of"),
    ({"fault_bus": "16"}, "bus must be one of"),
    ({"tripped_line": (1, 3)}, "no branch joins buses 1 and 3"),
    ({"tripped_line": (4, 14)}, "does not touch the faulted bus 16"),
    ({"fault_bus": 30, "tripped_line": (2, 30)}, "islands the network"),
    ({"t_range": (0.5, 0.2)}, "t_range is empty"),
    ({"t_range": (0.3, 0.3)}, "t_range is empty"),
    ({"t_range": (0.0, 0.5)}, "0 < lo < hi"),
    ({"t_range": (-0.1, 0.5)}, "0 < lo < hi"),
    ({"t_range": (0.1, float("inf"))}, "0 < lo < hi"),
    ({"t_range": 0.5}, "two clearing times"),
    ({"tol": 0.0}, "tol must be"),
    ({"tol": 5.0}, "tol must be"),
    ({"method": "energy"}, "method must be one of"),
    ({"n_grid": 1}, "n_grid must be"),
    ({"method": "nn"}, "needs model="),
    ({"method": "nn", "model": "models/vdp"}, "trained on system 'vdp'"),
    ({"method": "nn", "model": "models/ne39", "tripped_line": (16, 17)}, "tripping"),
])
def test_bad_input(ne39, kwargs, match):
    args = {"fault_bus": 16, **kwargs}
    with pytest.raises(ValueError, match=match) as err:
        zx.critical_clearing_time(ne39, **args)
    assert "\n" not in str(err.value)


def test_not_ne39():
    with pytest.raises(ValueError, match="needs an NE39 system, got ReversedVanDerPol"):
        zx.critical_clearing_time(zx.load_system("vdp"), 16)


@pytest.mark.slow
@pytest.mark.parametrize("bus, line", [(b, None) for b in range(30, 40)] + SIX_TRIPS)
def test_zubov_within_3ms_of_time_domain(ne39, bus, line):
    kw = dict(tol=1e-3, t_range=(0.01, 2.0))
    td = zx.critical_clearing_time(ne39, bus, line, **kw)
    zb = zx.critical_clearing_time(ne39, bus, line, method="zubov", **kw)
    assert td.status == zb.status
    if td.status == "ok":
        assert abs(zb.cct - td.cct) <= 3e-3, (td.bracket, zb.bracket)


def test_time_domain_finds_the_first_switch_when_stability_is_not_monotone(ne39):
    """Bus 39: unstable for t_c in about (1.33, 1.8) s, stable again at 2 s. A bisection
    between the ends would call both stable; the scan finds the first switch."""
    ends = [no_slip_verdict(ne39, simulate_fault(ne39, 39, t)).verdict for t in (1.2, 1.6, 2.0)]
    assert ends == ["stable", "unstable", "stable"]
    res = zx.critical_clearing_time(ne39, 39, t_range=(1.2, 2.0), tol=0.02)
    assert res.status == "ok" and 1.2 < res.bracket[0] < res.bracket[1] < 1.6
    assert res.bracket[1] - res.bracket[0] <= 0.02


def _fake_result(method, cct, wall, fault_on=0.0):
    return {"cct": cct, "status": "ok", "wall_time": wall, "seconds_fault_on": fault_on,
            "method": method}


def test_study_summary_and_figures(tmp_path):
    from zubov_exp.transient import study

    rows = [
        {"case": "30", "time_domain": _fake_result("time_domain", 0.300, 4.0),
         "zubov": _fake_result("zubov", 0.302, 8.0), "nn": _fake_result("nn", 0.330, 0.5, 0.4),
         "zubov_error_ms": 2.0, "nn_error_ms": 30.0},
        {"case": "16 / 16-17", "time_domain": _fake_result("time_domain", 0.250, 6.0),
         "zubov": _fake_result("zubov", 0.254, 10.0), "nn": None,
         "zubov_error_ms": 4.0, "nn_error_ms": None},
    ]
    s = study.summarize(rows)
    assert s["seconds_per_cct_time_domain"] == pytest.approx(5.0)
    assert s["seconds_per_cct_zubov"] == pytest.approx(9.0)
    assert s["ratio_zubov_to_time_domain"] == pytest.approx(9.0 / 5.0)
    assert s["ratio_time_domain_to_nn"] == pytest.approx(4.0 / 0.5)  # the nn cases only
    assert s["ratio_time_domain_to_nn_without_fault_on"] == pytest.approx(4.0 / 0.1)
    assert (s["zubov_within_3ms"], s["zubov_cases"], s["zubov_max_error_ms"]) == (1, 2, 4.0)
    assert (s["nn_within_20ms"], s["nn_cases"]) == (0, 1)
    assert "ratio_time_domain_to_nn_batch" not in s
    # a batch of the nn cases: its seconds per CCT against those cases' time-domain seconds
    b = study.summarize(rows, {"n_cases": 1, "seconds_per_cct": 0.004})
    assert b["ratio_time_domain_to_nn_batch"] == pytest.approx(4.0 / 0.004)
    assert b["seconds_per_cct_nn_batch"] == 0.004 and b["nn_batch_cases"] == 1
    assert study.summarize(rows, {"n_cases": 2, "seconds_per_cct": 0.004})[
        "ratio_time_domain_to_nn_batch"] is None  # not the same cases on both sides
    bars = study.plot_bars(rows, tmp_path / "bars.png")
    curve = {"case": "30", "t_clear": [0.1, 0.2, 0.3, 0.4], "V": [0.1, 0.3, 0.9, 1.0],
             "V_NN": [0.1, 0.2, 0.5, 1.0], "time_domain": 0.3, "zubov": 0.302, "nn": None}
    figv = study.plot_v_curves([curve] * 4, tmp_path / "v.png")
    for p in (bars, figv):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


def test_undecided_is_reported_not_guessed(ne39):
    x = simulate_fault(ne39, 16, 0.1)
    v = no_slip_verdict(ne39, x, t_max=0.5, t_chunk=0.2)
    assert (v.verdict, v.reason, v.t) == ("undecided", "t_max", 0.5)
    res = zx.critical_clearing_time(ne39, 16, t_range=(0.05, 1.0), t_max=0.5)
    assert res.status == "undecided" and np.isnan(res.cct)
    assert res.details["undecided_t"] == pytest.approx(0.05)


def test_the_pipeline_stage_reads_its_config_and_resumes(app_cfg, monkeypatch, tmp_path):
    """``+experiment=ne39_cct``: the ``cct`` settings reach the study (tol, range, D of the
    system, model folder), the summary goes to ``metrics/ne39_cct/cct.json`` and a rerun
    with the same settings recomputes no case."""
    from zubov_exp.app.main import run
    from zubov_exp.transient import study

    calls = []

    def fake_case(system, bus, line, model, settings):
        calls.append((bus, line, settings, model))
        r = _fake_result("time_domain", 0.2 + 0.01 * bus / 30, 1.0)
        return {"case": study.case_label(bus, line), "time_domain": r, "zubov": r, "nn": None,
                "zubov_error_ms": 0.0, "nn_error_ms": None}

    monkeypatch.setattr(study, "run_case", fake_case)
    monkeypatch.setattr(study, "warm_up_zubov", lambda system, bus, line, settings: 0.0)
    monkeypatch.setattr(study, "v_curves", lambda system, bus, line, model, t_range, n, zkw: {
        "t_clear": list(np.linspace(*t_range, n)), "V": [0.5] * n})
    over = ("cct.cases=2", "cct.tol=0.002", "cct.t_range=[0.05,1.5]", "cct.model=null",
            "cct.curve_points=3", "system.D=80", "tracking.enabled=false")
    run(app_cfg(*over, experiment="ne39_cct"))
    assert [(b, ln) for b, ln, _, _ in calls] == [(30, None), (31, None)]
    assert calls[0][2] == {"tol": 0.002, "t_range": [0.05, 1.5], "D": 80.0, "model": None,
                           "method_defaults": "critical_clearing_time", "model_sha256": None,
                           "zubov_engine": "dop853 rtol 1e-08 atol 1e-10"}
    assert calls[0][3] is None
    summary = json.loads((tmp_path / "figures/metrics/ne39_cct/cct.json").read_text())
    assert summary["zubov_cases"] == 2 and summary["zubov_within_3ms"] == 2
    assert (tmp_path / "figures/ne39_cct_bars.png").is_file()
    run(app_cfg(*over, experiment="ne39_cct"))
    assert len(calls) == 2, "the rerun recomputed cases it already held"
    run(app_cfg(*over, experiment="ne39_cct_holdout"))  # its own table and figures
    assert (tmp_path / "figures/ne39_cct_holdout_bars.png").is_file()
    assert (tmp_path / "figures/metrics/ne39_cct_holdout/cct.json").is_file()



def test_stage_and_command_line_defaults_are_the_apis(monkeypatch):
    """One set of numbers: the ``cct`` stage's tol and t_range are those of
    ``critical_clearing_time``, and the study's command line takes the stage's."""
    import inspect

    from zubov_exp.config import CCTConfig
    from zubov_exp.transient import study

    api = inspect.signature(zx.critical_clearing_times).parameters
    cfg = CCTConfig()
    assert cfg.tol == api["tol"].default == inspect.signature(
        zx.critical_clearing_time).parameters["tol"].default
    assert tuple(cfg.t_range) == tuple(api["t_range"].default)
    seen = {}

    def fake_study(system, model, settings, out, figures, n, points, echo):
        seen.update(settings=settings, n=n, points=points, D=system.D.tolist())
        return {"summary": {}}

    monkeypatch.setattr(study, "run_study", fake_study)
    study.main(["--out", "x.json", "--model", ""])
    assert seen["settings"]["tol"] == cfg.tol and seen["settings"]["t_range"] == list(cfg.t_range)
    assert (seen["n"], seen["points"]) == (cfg.cases, cfg.curve_points)
    assert seen["D"] == zx.load_system("ne39").D.tolist()


# ---- nn: states outside the model's region are unstable (issue 26) -----------------------

NOSLIP = Path(__file__).resolve().parents[1] / "models" / "ne39_noslip"
CCT_CASES = Path(__file__).resolve().parents[1] / "paper_figures/metrics/ne39_cct/cct_cases.json"


class _Extrapolating:
    """A model that calls states outside its region by ``V_NN < level`` (the old rule)."""

    def __init__(self, model):
        self.model = model
        self.system, self.dim = model.system, model.dim

    def in_region(self, x):
        return self.model.in_region(x)

    def predict_doa(self, x, level=None, outside="unstable"):
        return self.model.predict_doa(x, level, outside="extrapolate")


def _time_domain_ccts() -> dict:
    rows = json.loads(CCT_CASES.read_text())["cases"]
    return {r["bus"]: r["time_domain"]["cct"] for r in rows if r["tripped_line"] is None}


@pytest.mark.skipif(not NOSLIP.exists() or not CCT_CASES.exists(),
                    reason="models/ne39_noslip or the ne39_cct table missing")
def test_nn_cct_errs_early_where_the_trajectory_leaves_the_region(ne39):
    """models/ne39_noslip was trained on the box R, which the fault-on trajectory of bus 31
    leaves: the states outside count as unstable (the CCT comes before the time-domain one,
    and the result counts them), where the old extrapolating rule came out late."""
    from zubov_exp.transient import critical_clearing_times

    model = zx.load_model(NOSLIP)
    td = _time_domain_ccts()[31]
    new, = critical_clearing_times(ne39, [(31, None)], method="nn", model=model)
    old, = critical_clearing_times(ne39, [(31, None)], method="nn", model=_Extrapolating(model))
    assert new.status == old.status == "ok"
    assert new.cct < td < old.cct
    assert new.details["n_outside_region"] > 0
    assert new.details["n_outside_region"] == sum(
        lv["outside_model_region"] for lv in new.details["levels"])
    # the bracket's stable end lies in the region, its unstable end is the model's verdict
    a, b = (simulate_fault(ne39, 31, t) for t in new.bracket)
    assert model.in_region(a[None])[0] and model.predict_doa(a[None])[0]
    assert not model.predict_doa(b[None])[0]


@pytest.mark.slow
@pytest.mark.skipif(not NOSLIP.exists() or not CCT_CASES.exists(),
                    reason="models/ne39_noslip or the ne39_cct table missing")
def test_no_nn_cct_of_the_plain_noslip_model_is_late(ne39):
    """Issue 26: with models/ne39_noslip (region: the plain box R) no no-trip CCT comes out
    later than the time-domain one (those of paper_figures/metrics/ne39_cct/cct_cases.json)."""
    from zubov_exp.transient import critical_clearing_times

    td = _time_domain_ccts()
    assert sorted(td) == list(range(30, 40))
    res = critical_clearing_times(ne39, [(b, None) for b in sorted(td)], method="nn",
                                  model=zx.load_model(NOSLIP))
    late = {r.fault_bus: (r.cct, td[r.fault_bus]) for r in res
            if r.status != "ok" or not r.cct <= td[r.fault_bus]}
    assert not late, late
