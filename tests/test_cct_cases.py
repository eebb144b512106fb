"""The CCT study's cases, figure cases, model and ANDES comparison are configuration
(``cct.fault_cases``, ``cct.figure_cases``, ``cct.model``, ``cct.andes``): NE39's defaults
are the study's old hard-coded cases, and ``+experiment=wecc_cct`` runs the same study on
WECC beside ANDES's seconds per CCT (issue 24, item 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import zubov_exp as zx
from zubov_exp.config import CCTConfig, fault_case_list, validate
from zubov_exp.errors import ConfigError
from zubov_exp.paths import REPO_ROOT
from zubov_exp.transient import study

#: The NE39 study's cases as transient/study.py hard-coded them before they became
#: configuration (``CASES`` and ``FIGURE_CASES`` there): the spec the defaults must keep.
OLD_NE39_CASES = [(b, None) for b in range(30, 40)] + [
    (16, (16, 17)), (4, (4, 14)), (21, (21, 22)), (26, (26, 29)), (15, (15, 16)), (2, (2, 3))]
OLD_NE39_FIGURE_CASES = [(31, None), (34, None), (38, None), (16, (16, 17))]
ANDES = REPO_ROOT / "paper_figures" / "metrics" / "wecc" / "andes_cct.json"


def test_ne39_cases_are_the_old_hard_coded_ones(app_cfg):
    """The defaults (the study's command line), ``+experiment=ne39_cct`` and the table the
    ne39_cct stage recorded hold the same 16 cases in the same order, and the same figure
    cases: NE39's study computes the table it did before."""
    assert study.default_cases() == (OLD_NE39_CASES, OLD_NE39_FIGURE_CASES)
    c = validate(app_cfg(experiment="ne39_cct")).cct
    assert fault_case_list("cct.fault_cases", c.fault_cases) == OLD_NE39_CASES
    assert fault_case_list("cct.figure_cases", c.figure_cases) == OLD_NE39_FIGURE_CASES
    assert c.andes is None and c.model == "models/ne39_transient"
    holdout = validate(app_cfg(experiment="ne39_cct_holdout")).cct
    assert fault_case_list("cct.fault_cases", holdout.fault_cases)[:holdout.cases] == OLD_NE39_CASES[:10]
    recorded = REPO_ROOT / "paper_figures" / "metrics" / "ne39_cct" / "cct_cases.json"
    if recorded.is_file():
        labels = [r["case"] for r in json.loads(recorded.read_text())["cases"]]
        assert labels == [study.case_label(b, ln) for b, ln in OLD_NE39_CASES]


def test_wecc_cct_experiment(app_cfg):
    """wecc_cct: every bus of the ANDES check without a trip, then tripped branches at some
    of them; models/wecc; the ANDES check's range and tol; figure cases among its cases."""
    cfg = app_cfg(experiment="wecc_cct")
    assert cfg.system.name == "wecc" and cfg.name == "wecc_cct"
    c = validate(cfg).cct
    cases = fault_case_list("cct.fault_cases", c.fault_cases)
    checked = json.loads(ANDES.read_text())
    buses = [f["bus"] for f in checked["faults"]]
    assert [b for b, ln in cases if ln is None] == buses
    trips = [(b, ln) for b, ln in cases if ln is not None]
    assert len(trips) >= 3 and all(b in ln for b, ln in trips)
    assert set(fault_case_list("cct.figure_cases", c.figure_cases)) <= set(cases)
    assert c.model == "models/wecc" and (REPO_ROOT / c.model / "model.pt").is_file()
    assert list(c.t_range) == checked["settings"]["t_range"] and c.tol == checked["settings"]["tol"]
    assert c.andes == "paper_figures/metrics/wecc/andes_cct.json"


@pytest.mark.parametrize("value, match", [
    ([], "non-empty list of faults"),
    ("30", "non-empty list of faults"),
    ([30, "31"], "got '31'"),
    ([[16, [16]]], r"got \[16, \[16\]\]"),
    ([[16, 17, 18]], r"got \[16, 17, 18\]"),
    ([True], "got True"),
])
def test_bad_fault_cases_are_one_line_config_errors(value, match):
    with pytest.raises(ConfigError, match=match) as err:
        CCTConfig(fault_cases=value)
    assert "\n" not in str(err.value) and "cct.fault_cases" in str(err.value)
    with pytest.raises(ConfigError, match="cct.figure_cases"):
        CCTConfig(figure_cases=[[31, None], "x"])


def test_fault_case_entries():
    assert fault_case_list("k", [30, [31, None], [16, [16, 17]], (2, (2, 3))]) == [
        (30, None), (31, None), (16, (16, 17)), (2, (2, 3))]


def test_andes_reference_must_exist_and_be_of_the_grid(tmp_path):
    with pytest.raises(ConfigError, match="cct.andes must be the JSON .* no such file"):
        CCTConfig(andes="paper_figures/metrics/wecc/none.json")
    with pytest.raises(ValueError, match="holds ANDES CCTs of system 'wecc', not of 'ne39'"):
        study.andes_reference(ANDES, "ne39")
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(ValueError, match="cct.andes must be the JSON of ANDES CCTs") as err:
        study.andes_reference(bad, "wecc")
    assert "\n" not in str(err.value)


def _row(case, td, zb, nn, walls):
    def r(method, cct, wall):
        return None if cct is None else {"cct": cct, "status": "ok", "wall_time": wall,
                                         "seconds_fault_on": 0.0, "method": method}

    return {"case": case, "time_domain": r("time_domain", td, walls[0]),
            "zubov": r("zubov", zb, walls[1]), "nn": r("nn", nn, walls[2]),
            "zubov_error_ms": abs(zb - td) * 1e3, "nn_error_ms": None if nn is None else abs(nn - td) * 1e3}


def test_andes_summary_sets_each_method_beside_andes_on_its_cases():
    """ANDES's seconds per CCT over the cases it has (buses whose ANDES run failed and
    tripped cases are left out), each method's over the same cases, and the ratios."""
    ref = study.andes_reference(ANDES, "wecc")
    assert ref["source"] == "paper_figures/metrics/wecc/andes_cct.json"  # not this machine's path
    faults = json.loads(ANDES.read_text())["faults"]
    ok = [f for f in faults if f["andes"]["status"] == "ok"]
    assert sorted(ref["faults"]) == sorted(str(f["bus"]) for f in ok)
    assert sorted(ref["failed"]) == sorted(f["bus"] for f in faults if f["andes"]["status"] != "ok")
    a, b = ok[0], ok[1]
    rows = [_row(str(a["bus"]), a["cct"], a["cct"], a["cct"] - 0.05, (2.0, 1.0, 0.01)),
            _row(str(b["bus"]), b["cct"], b["cct"], b["cct"] - 0.05, (4.0, 3.0, 0.03)),
            _row(str(ref["failed"][0]), 0.3, 0.3, 0.3, (9.0, 9.0, 9.0)),  # no ANDES CCT
            _row(f"{a['bus']} / 1-2", 0.3, 0.3, None, (9.0, 9.0, 9.0))]  # a trip
    s = study.summarize(rows, {"n_cases": 3, "seconds_per_cct": 0.002}, None, ref)
    guided = np.mean([a["andes"]["seconds"], b["andes"]["seconds"]])
    bisection = np.mean([a["andes"]["seconds_bisection"], b["andes"]["seconds_bisection"]])
    assert s["andes_cases"] == 2
    assert s["seconds_per_cct_andes"] == pytest.approx(guided, rel=1e-12)
    assert s["seconds_per_cct_andes_bisection"] == pytest.approx(bisection, rel=1e-12)
    for method, own in (("time_domain", 3.0), ("zubov", 2.0), ("nn", 0.02), ("nn_batch", 0.002)):
        assert s[f"seconds_per_cct_{method}_on_andes_cases"] == pytest.approx(own, rel=1e-12)
        assert s[f"ratio_andes_to_{method}"] == pytest.approx(guided / own, rel=1e-12)
        assert s[f"ratio_andes_bisection_to_{method}"] == pytest.approx(bisection / own, rel=1e-12)
    diff = max(abs(f["andes"]["cct"] - f["cct"]) for f in (a, b)) * 1e3
    assert s["andes_max_diff_ms_to_time_domain"] == pytest.approx(diff, abs=1e-9)
    assert "andes_cases" not in study.summarize(rows)


def test_the_wecc_stage_runs_its_cases_and_names_its_figures(app_cfg, monkeypatch, tmp_path):
    """``+experiment=wecc_cct``: the configured cases reach the study in order, the nn
    warm-up and batch take its no-trip cases, the V figure its figure cases, the table holds
    ANDES's CCTs and the summary the ratios; the figures are ``wecc_cct_*`` (drawn by fakes
here: tests/test_cct.py renders them)."""
    from zubov_exp.app.main import run

    calls, curves, batches = [], [], []

    def fake_case(system, bus, line, model, settings):
        calls.append((bus, line))
        r = {"cct": 0.2, "status": "ok", "wall_time": 1.0, "seconds_fault_on": 0.0}
        return {"case": study.case_label(bus, line), "time_domain": r, "zubov": r,
                "nn": None if line is not None else dict(r, wall_time=0.01),
                "zubov_error_ms": 0.0, "nn_error_ms": 0.0}

    monkeypatch.setattr(study, "run_case", fake_case)
    monkeypatch.setattr(study, "warm_up_zubov", lambda system, bus, line, settings: 0.0)
    monkeypatch.setattr(study, "warm_up_nn", lambda system, model, settings, bus: calls.append(("warm", bus)) or 0.0)
    monkeypatch.setattr(study, "nn_batch", lambda system, cases, model, settings, rows: batches.append(
        cases) or {"n_cases": len(cases), "wall_time": 0.01, "seconds_per_cct": 0.01 / len(cases),
                   "repeats": 1})
    monkeypatch.setattr(study, "v_curves", lambda system, bus, line, model, t_range, n, zkw: curves.append(
        (bus, line)) or {"t_clear": list(np.linspace(*t_range, n)), "V": [0.5] * n})
    drawn = []  # (figure file, what it shows); rendering: tests/test_cct.py
    monkeypatch.setattr(study, "plot_v_curves", lambda c, path, label: drawn.append(
        (path.name, [x["case"] for x in c], label)) or path)
    monkeypatch.setattr(study, "plot_bars", lambda rows, path: drawn.append(
        (path.name, [r["case"] for r in rows], None)) or path)
    composed = app_cfg("cct.cases=13", "cct.curve_points=3", "tracking.enabled=false",
                       experiment="wecc_cct")
    cfg = validate(composed).cct
    run(composed)
    cases = fault_case_list("cct.fault_cases", cfg.fault_cases)[:13]
    assert calls == [("warm", 2)] + cases
    assert batches[0] == [(b, ln) for b, ln in cases if ln is None]
    assert curves == [c for c in fault_case_list("cct.figure_cases", cfg.figure_cases) if c in cases]
    table = json.loads((tmp_path / "figures/metrics/wecc_cct/cct_cases.json").read_text())
    assert table["andes"]["faults"]["2"]["cct"] == pytest.approx(0.3611953125, abs=1e-12)
    summary = json.loads((tmp_path / "figures/metrics/wecc_cct/cct.json").read_text())
    assert summary["andes_cases"] == 6 and summary["ratio_andes_to_nn"] > 1000
    labels = [study.case_label(b, ln) for b, ln in cases]
    assert drawn == [("wecc_cct_V.png", [study.case_label(b, ln) for b, ln in curves],
                      "V_NN (models/wecc)"), ("wecc_cct_bars.png", labels, None)]
    assert (tmp_path / "figures").is_dir() and not list((tmp_path / "figures").glob("ne39*"))


def test_algorithm1_leaves_torchs_thread_count_alone():
    """A ``zubov`` CCT leaves torch's thread count as it found it (the compiled kernel's
    OpenMP threads would raise it, and the next ``nn`` search's tiny batches run slower)."""
    import torch

    before = torch.get_num_threads()
    try:
        torch.set_num_threads(1)
        s = zx.load_system("wscc9", D_missing=2.0)
        res = zx.critical_clearing_time(s, 7, method="zubov", tol=0.05, t_range=(0.01, 1.0))
        assert res.status == "ok"
        assert torch.get_num_threads() == 1
    finally:
        torch.set_num_threads(before)
