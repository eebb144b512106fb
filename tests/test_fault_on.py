"""Fault-on trajectories for V_NN: the stacked march, the fault-on state sampler, and the
batched ``nn`` CCT search (against one case at a time and against scipy at tight tolerances)."""

from __future__ import annotations

import numpy as np
import pytest

import zubov_exp as zx
from zubov_exp.config import ConfigError, FaultOnConfig
from zubov_exp.data.fault_on import fault_on_states
from zubov_exp.systems.ne39 import angle_drift
from zubov_exp.systems.ne39_fault import simulate_fault
from zubov_exp.transient.cct import _grid_search, _grid_search_many, critical_clearing_times
from zubov_exp.transient.faults import FaultOnMarch, fault_case


@pytest.fixture(scope="module")
def ne39():
    return zx.load_system("ne39")


def test_march_matches_scipy_per_case_at_tight_tolerance(ne39):
    """Three faults marched together in uneven spans, read back anywhere covered, against
    one DOP853 run per fault at rtol 1e-10 (simulate_fault)."""
    cases = [fault_case(ne39, b) for b in (31, 16, 39)]
    march = FaultOnMarch(cases, rtol=1e-9, atol=1e-9)
    march.advance([0, 1, 2], 0.2)
    march.advance([0, 2], 0.45)  # case 1 stays behind
    march.advance([1], 0.3)
    assert march.frontier.tolist() == [0.45, 0.3, 0.45] and march.n_runs == 3
    for i, c in enumerate(cases):
        for t in (0.0, 0.05, 0.2, 0.21, march.frontier[i]):
            ref = simulate_fault(ne39, c.bus, t)
            assert np.abs(march.states(i, [t])[0] - ref).max() < 1e-6, (c.bus, t)


def test_march_refuses_times_it_has_not_reached(ne39):
    march = FaultOnMarch([fault_case(ne39, 31), fault_case(ne39, 32)])
    march.advance([0], 0.1)
    with pytest.raises(ValueError, match=r"outside \[0, 0.1\] s covered so far"):
        march.states(0, [0.2])
    with pytest.raises(ValueError, match=r"outside \[0, 0\] s covered so far"):
        march.states(1, [0.05])
    assert np.array_equal(march.states(1, [0.0])[0], ne39.equilibrium)  # nothing marched yet
    for bad in (0.0, -1.0, np.inf, np.nan):
        with pytest.raises(ValueError, match="h_max must be a positive number of seconds"):
            FaultOnMarch([fault_case(ne39, 31)], h_max=bad)


def test_compiled_right_hand_side_is_swing_rhs(ne39):
    """The kernel's f is :func:`swing_rhs` on the fault-on network, to round-off."""
    from zubov_exp.systems.ne39 import swing_rhs
    from zubov_exp.systems.ne39_fault import fault_on_params
    from zubov_exp.transient.swing_kernel import swing_rhs_one

    rng = np.random.default_rng(0)
    for bus in (31, 16, 4):
        p = fault_on_params(ne39, bus)
        for y in ne39.equilibrium + rng.normal(0, [3.0, 2.0] * 10, (5, 20)):
            got = np.empty(20)
            swing_rhs_one(y, p["E"], p["Pm"], p["c"], p["Dn"], p["K"], got, np.empty(20))
            ref = swing_rhs(y, p)
            assert np.abs(got - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max())


def _knots(march, i):
    march.states(i, [0.0])  # builds the read-back store
    TS, YS, FS, RS, starts, stops = march._store
    return tuple(a[starts[i]:stops[i]] for a in (TS, YS, FS, RS))


def test_dense_output_is_the_pairs_fourth_order_one(ne39):
    """Between steps the read-back is the 5(4) pair's continuous extension: at loose
    tolerance and long steps it is as close to DOP853 at 1e-10 at mid-steps as at the steps
    themselves, while the cubic Hermite part alone (its quartic term dropped) is ten times worse.
    The quartic term is what ``Tableau.dense`` adds."""
    from zubov_exp.transient.swing_kernel import dense_eval

    case = fault_case(ne39, 31)
    march = FaultOnMarch([case], rtol=1e-8, atol=1e-8, h_max=1.0)
    march.advance([0], 0.6)
    ts, ys, fs, rs = _knots(march, 0)
    assert len(ts) < 30  # long steps (28 ms on average)
    mid = 0.5 * (ts[:-1] + ts[1:])
    ref = case.fault_on(0.6)
    at_knots = np.abs(ys - ref(ts)).max()
    dense = np.abs(march.states(0, mid) - ref(mid)).max()
    hermite = np.empty((mid.size, 20))
    dense_eval(ts, ys, fs, np.zeros_like(rs), np.zeros(1, np.int64),
               np.array([ts.size], np.int64), np.zeros(mid.size, np.int64), mid, hermite)
    hermite_err = np.abs(hermite - ref(mid)).max()
    assert dense < 2 * at_knots, (dense, at_knots)  # measured: 3.1e-7 and 2.9e-7
    assert hermite_err > 5 * dense, (hermite_err, dense)  # measured: 3.6e-6


def test_march_runs_past_one_calls_room_and_stops_at_a_pole_slip(ne39):
    """Over 256 steps in one advance (the kernel's room per call) it carries on from where
    it stopped; with ``slip`` a case stops at the first step after which a COI-relative
    angle has drifted that far from the equilibrium's."""
    case = fault_case(ne39, 33)
    march = FaultOnMarch([case], rtol=1e-9, atol=1e-9, h_max=0.002)
    march.advance([0], 0.7)
    assert march.n_steps > 256 and march.frontier[0] == 0.7
    ref = case.fault_on(0.7)
    t = np.linspace(0, 0.7, 71)
    assert np.abs(march.states(0, t) - ref(t)).max() < 1e-6
    slipping = FaultOnMarch([case, fault_case(ne39, 34)])
    slipping.advance([0, 1], 2.0, slip=np.pi)
    for i in range(2):
        ts, ys, _, _ = _knots(slipping, i)
        drift = np.abs(angle_drift(ys, ne39.H, ne39.equilibrium[1::2])).max(1)
        assert slipping.frontier[i] == ts[-1] < 2.0
        assert drift[-1] > np.pi >= drift[:-1].max()
    slipping.advance([0], 2.0)  # and on from there without the stop
    assert slipping.frontier.tolist() == [2.0, ts[-1]]


def _fake_judge(switch, flip=None):
    """Stable below ``switch``; stable again above ``flip`` (a non-monotone case)."""
    def judge(t):
        t = np.asarray(t)
        st = t < switch
        if flip is not None:
            st |= t > flip
        return st, {"n": len(t)}
    return judge


def test_lockstep_grid_search_is_the_single_one_per_case():
    """_grid_search_many runs each search exactly as _grid_search would, whatever the
    others do (different switches, one stable at the end, one unstable at the start, one
    with a return to stability)."""
    specs = [(0.3137, None), (5.0, None), (0.0, None), (0.91, 1.4), (0.0102, None)]
    judges = [_fake_judge(*s) for s in specs]
    many = _grid_search_many(lambda ts, ids: [judges[i](t) for i, t in zip(ids, ts)],
                             len(specs), 0.01, 2.0, 1e-3, 45)
    for judge, got in zip(judges, many):
        assert got == _grid_search(judge, 0.01, 2.0, 1e-3, 45)
    assert [g[1] for g in many] == ["ok", "stable_at_end", "unstable_at_start", "ok", "ok"]
    assert many[0][0][0] < 0.3137 <= many[0][0][1] and many[0][0][1] - many[0][0][0] <= 1e-3
    assert many[3][3][0]["contradictions"]  # the return to stability is recorded


def test_refinement_levels_and_the_fast_linspace():
    from zubov_exp.transient.cct import _linspace, refine_grid

    rng = np.random.default_rng(5)
    for _ in range(2000):
        a = rng.uniform(0, 2)
        b, n = a + rng.uniform(1e-6, 2), int(rng.integers(2, 60))
        assert np.array_equal(_linspace(a, b, n), np.linspace(a, b, n))
    assert refine_grid(0.01, 2.0, 1e-3, 45) == 6  # 45.2 ms / 7^2 = 0.92 ms; 6^2 would not do
    for lo, hi, tol, n in ((0.01, 2.0, 1e-3, 45), (0.1, 0.7, 1e-4, 10), (0.0, 1.0, 0.3, 2)):
        k, w = refine_grid(lo, hi, tol, n), (hi - lo) / (n - 1)
        assert w / (k + 1) ** 2 <= tol and (k == 1 or w / k ** 2 > tol)
    # three levels (45, then 6, then 6) run as the lockstep and the single search alike
    judges = [_fake_judge(0.3137), _fake_judge(1.234567)]
    many = _grid_search_many(lambda ts, ids: [judges[i](t) for i, t in zip(ids, ts)],
                             2, 0.01, 2.0, 1e-3, 45, 6)
    for judge, got in zip(judges, many):
        assert got == _grid_search(judge, 0.01, 2.0, 1e-3, 45, 6)
        assert got[1] == "ok" and len(got[3]) == 3 and got[0][1] - got[0][0] <= 1e-3
        assert [len(lv["t_clear"]) for lv in got[3]] == [45, 6, 6]


@pytest.fixture(scope="module")
def model():
    return zx.load_model("models/ne39_noslip")


def test_batched_nn_equals_one_case_at_a_time(ne39, model):
    cases = [(31, None), (38, None), (35, None)]
    batch = critical_clearing_times(ne39, cases, method="nn", model=model)
    for (bus, _), res in zip(cases, batch):
        one = zx.critical_clearing_time(ne39, bus, method="nn", model=model)
        assert res.status == one.status and res.bracket == pytest.approx(one.bracket, abs=1e-12)
        assert res.details["batch_cases"] == 3 and one.details["batch_cases"] == 1
    # the march stopped short of the range's end for every case (it needs x_f only up to the
    # first unstable grid point)
    assert max(batch[0].details["fault_on_end"]) < 2.0


def test_nn_bracket_ends_are_the_models_verdicts_on_tight_trajectories(ne39, model):
    """The loose fault-on march (rtol 1e-6) does not move the verdicts: at both ends of each
    bracket the verdict on the rtol 1e-10 state is the one the search saw."""
    for res in critical_clearing_times(ne39, [(31, None), (33, None)], method="nn", model=model):
        assert res.status == "ok"
        a, b = (simulate_fault(ne39, res.fault_bus, t) for t in res.bracket)
        assert model.predict_doa(a[None])[0] and not model.predict_doa(b[None])[0]


@pytest.mark.parametrize("cases, match", [
    ([], "non-empty list"),
    ([31], "non-empty list"),
    ([(31, None, 1)], "non-empty list"),
    ([(31, None), (40, None)], "bus must be one of"),
    ([(31, None), (16, (16, 17))], "tripping"),
])
def test_batched_bad_input(ne39, model, cases, match):
    with pytest.raises(ValueError, match=match) as err:
        critical_clearing_times(ne39, cases, method="nn", model=model)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("key, value", [("nn_chunk", 0.0), ("nn_rtol", -1e-6), ("nn_chunk", True)])
def test_bad_nn_options(ne39, model, key, value):
    with pytest.raises(ValueError, match=f"{key} must be a positive number"):
        zx.critical_clearing_time(ne39, 31, method="nn", model=model, **{key: value})


@pytest.mark.parametrize("value", [0, -2, 2.5, True, "6"])
def test_bad_n_refine(ne39, model, value):
    with pytest.raises(ValueError, match=f"n_refine must be an integer >= 1, got {value!r}"):
        zx.critical_clearing_time(ne39, 31, method="nn", model=model, n_refine=value)


def test_nn_default_search_is_three_levels_and_one_march_per_level_one(ne39, model):
    """The default nn search: 45 clearing times, then 6 and 6 in the bracket; the first
    march stops at each case's pole slip, so one V_NN call judges the whole first level of
    cases whose first unstable grid point lies before it."""
    res = critical_clearing_times(ne39, [(31, None), (35, None)], method="nn", model=model)
    for r in res:
        assert r.status == "ok" and r.bracket[1] - r.bracket[0] <= 1e-3
        assert [len(lv["t_clear"]) for lv in r.details["levels"]] == [45, 6, 6]
    assert res[0].details["predict_calls"] == 3 and res[0].details["marches"] == 1


def test_fault_on_states_lie_on_or_near_the_trajectories(ne39):
    a = fault_on_states(ne39, [16, 31], 40, seed=3, clean_fraction=0.5)
    b = fault_on_states(ne39, [16, 31], 40, seed=3, clean_fraction=0.5)
    assert np.array_equal(a.x, b.x) and a.x.shape == (80, 20)
    assert sorted(a.t_hi) == [16, 31] and all(0 < v <= 2.0 for v in a.t_hi.values())
    ref = np.array([simulate_fault(ne39, int(bus), t) for bus, t in zip(a.bus, a.t_clear)])
    dev = np.abs(a.x - ref).max(1)
    assert (a.t_clear <= np.array([a.t_hi[int(k)] for k in a.bus])).all()
    clean = dev < 1e-6
    assert 0.3 < clean.mean() < 0.7  # about half of them noiseless
    assert (dev[~clean] < 5.0).all()
    # t_hi: the first time some COI-relative angle has drifted pi (on a 1 ms grid)
    for bus, hi in a.t_hi.items():
        drift = lambda t, bus=bus: np.abs(angle_drift(simulate_fault(ne39, bus, t), ne39.H,  # noqa: E731
                                             ne39.equilibrium[1::2])).max()
        assert hi == 2.0 or (drift(hi) > np.pi >= drift(hi - 1e-3))


def test_perturbed_starts_leave_the_equilibrium_trajectory_out(ne39):
    """With ``starts`` the clean states lie on fault-on trajectories from perturbed pre-fault
    states: none on the one from the equilibrium (the CCT study's), all near it."""
    a = fault_on_states(ne39, [31], 60, seed=4, clean_fraction=1.0, starts=6, start_omega=0.3,
                        start_delta=0.03)
    ref = np.array([simulate_fault(ne39, 31, t) for t in a.t_clear])
    dev = np.abs(a.x - ref).max(1)
    assert dev.min() > 1e-3 and np.median(dev) < 2.0
    few = fault_on_states(ne39, [31, 16], 4, seed=4, starts=24, start_omega=0.3)  # < starts
    assert few.x.shape == (8, 20) and sorted(few.t_hi) == [16, 31]
    one = fault_on_states(ne39, [31], 60, seed=4, clean_fraction=1.0)
    assert np.abs(one.x - np.array([simulate_fault(ne39, 31, t) for t in one.t_clear])).max() < 1e-6


@pytest.mark.parametrize("kwargs, match", [
    ({"buses": []}, "at least one bus"),
    ({"starts": 0}, "starts must be >= 1"),
    ({"start_omega": -0.1}, "start_omega and start_delta must be >= 0"),
    ({"n_per_bus": 0}, "n_per_bus must be >= 1"),
    ({"boundary_pairs": -1}, "boundary_pairs must be >= 0"),
    ({"t_max": 0.0}, "t_max must be a positive"),
    ({"noise_omega": -1.0}, "noise_omega and noise_delta must be >= 0"),
    ({"clean_fraction": 1.5}, r"clean_fraction must lie in \[0, 1\]"),
])
def test_fault_on_config_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        FaultOnConfig(**kwargs)


@pytest.mark.slow  # NE39 Algorithm 1 on a few hundred states, and two tiny trainings
def test_fault_on_stage_feeds_training_and_resumes(app_cfg, tmp_path):
    """``+experiment=ne39_transient`` shrunk: stage generate_fault_on writes each split's
    fault-on part beside the box part; train sees both (its region box grows to hold the
    fault-on samples), evaluate reports the part alone; a rerun reuses the files."""
    import os

    from zubov_exp.app import run
    from zubov_exp.app.context import Context
    from zubov_exp.app.datasets import datasets_of
    from zubov_exp.config import validate
    from zubov_exp.models import load_model
    from zubov_exp.systems.registry import build_system

    cfg = app_cfg("data.n_traj=40", "data.n_traj_train=60", "data.boundary_pairs=0",
                  "data.fault_on.buses=[31,16]", "data.fault_on.n_per_bus=30",
                  "data.fault_on.n_per_bus_eval=12", "data.fault_on.starts=3",
                  "data.fault_on.boundary_pairs=6", "data.boundary_steps=2",
                  "trainer=tiny", "trainer.lbfgs_steps=0", "trainer@model.classifier_trainer=tiny",
                  f"evaluate.export={tmp_path}/exported", "tracking.enabled=false",
                  "stages=[generate,generate_fault_on,train,evaluate]", experiment="ne39_transient")
    out = run(cfg)
    g = out["generate_fault_on"]
    assert g["train_n_states"] == 60 and g["val_n_states"] == 24 and g["calib_n_states"] == 24
    assert g["train_n_boundary_points"] == 12 and g["val_n_boundary_points"] == 0
    assert 0 < g["train_n_stable"] < 60
    ctx = Context(validate(cfg), build_system(cfg.system))  # the stages' view of the data
    box, part, both = (datasets_of(ctx).load("train", p) for p in ("box", "fault_on", "all"))
    assert len(box["V"]) == out["generate"]["train_size"] and len(part["V"]) == g["train_size"]
    assert len(both["V"]) == len(box["V"]) + len(part["V"])
    assert np.array_equal(both["x"][len(box["V"]):], part["x"])
    assert set(np.unique(part["bus"][part["traj"] >= 0])) == {16, 31}
    model = load_model(tmp_path / "exported")
    xs = part["x"][part["kind"] == 0]
    reg = model.regressor
    assert (xs >= reg.region_low).all() and (xs <= reg.region_high).all()
    assert (reg.region_high[0::2] > ctx.system.region.high[0::2]).any()  # grown past R
    assert "val_fault_on_rmse" in out["evaluate"]
    path = datasets_of(ctx).fault_on_path("train")
    mtime = os.stat(path).st_mtime_ns
    again = run(cfg)
    assert os.stat(path).st_mtime_ns == mtime  # reused, not recomputed
    assert again["generate_fault_on"]["train_hash"] == g["train_hash"]


def test_study_batch_row_checks_itself_against_the_single_runs(ne39, model):
    from zubov_exp.transient import study

    cases = [(31, None), (38, None)]
    settings = {"tol": 1e-3, "t_range": [0.01, 2.0]}
    rows = [{"case": study.case_label(b, l), "nn": study._row(zx.critical_clearing_time(
        ne39, b, l, method="nn", model=model))} for b, l in cases]
    got = study.nn_batch(ne39, cases, model, settings, rows, repeats=3)
    assert got["n_cases"] == 2 and got["same_brackets_as_single"] is True
    assert got["repeats"] == len(got["wall_times"]) == 3
    assert got["wall_time"] == pytest.approx(float(np.median(got["wall_times"])))
    assert got["seconds_per_cct"] == pytest.approx(got["wall_time"] / 2)
    assert got["seconds_per_cct_best"] == pytest.approx(min(got["wall_times"]) / 2)
    s = study.summarize([{"case": "31", "time_domain": {"wall_time": 1.0, "status": "ok"},
                          "zubov": None,
                          "nn": {"wall_time": 0.01, "seconds_fault_on": 0.001, "status": "ok"},
                          "zubov_error_ms": None, "nn_error_ms": 1.0}],
                        {**got, "n_cases": 1})
    assert s["ratio_time_domain_to_nn_batch"] == pytest.approx(1.0 / got["seconds_per_cct"])
    assert s["ratio_time_domain_to_nn_batch_best"] == pytest.approx(1.0 / got["seconds_per_cct_best"])
    rows[1]["nn"]["bracket"] = [0.0, 1.0]
    assert study.nn_batch(ne39, cases, model, settings, rows, repeats=1)[
        "same_brackets_as_single"] is False


def test_training_without_the_fault_on_part_names_its_stage(app_cfg):
    from zubov_exp.app.context import Context
    from zubov_exp.app.datasets import datasets_of
    from zubov_exp.config import validate
    from zubov_exp.systems.registry import build_system

    cfg = app_cfg("data.fault_on.buses=[31]", experiment="ne39_transient")
    ctx = Context(validate(cfg), build_system(cfg.system))
    with pytest.raises(FileNotFoundError, match="run the 'generate_fault_on' stage first"):
        datasets_of(ctx).load("train", "fault_on")
    with pytest.raises(ValueError, match="part must be 'all', 'box' or 'fault_on'"):
        datasets_of(ctx).load("train", "boundary")


def test_fault_on_stage_refuses_a_config_without_it(app_cfg):
    from zubov_exp.app import run

    with pytest.raises(ConfigError, match="needs data.fault_on"):
        run(app_cfg("stages=[generate_fault_on]", "tracking.enabled=false", experiment="ne39_noslip"))
