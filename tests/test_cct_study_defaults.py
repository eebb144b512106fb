"""The CCT study's command line computes what the ``ne39_cct`` stage does, and a method that
finds no CCT says why (issue 23)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import zubov_exp as zx
from zubov_exp.paths import REPO_ROOT
from zubov_exp.systems.registry import build_system
from zubov_exp.transient import study


def _parsed(monkeypatch, *argv) -> dict:
    """What ``study.main(argv)`` would hand to ``run_study`` (the study itself faked)."""
    seen = {}

    def fake_study(system, model, settings, out, figures, n, points, echo):
        seen.update(settings=settings, model=model, n=n, points=points, system=system)
        return {"summary": {}, "cases": []}

    monkeypatch.setattr(study, "run_study", fake_study)
    monkeypatch.setattr(zx, "load_model", lambda folder: ("model", str(folder)))
    study.main(["--out", "x.json", *argv])
    return seen


def test_study_defaults_are_the_ne39_cct_stage(app_cfg, monkeypatch):
    """No option but ``--out``: the settings (model folder, tol, t_range, the system's D),
    the case count and the curve points of ``+experiment=ne39_cct``, which the app stage
    passes to the same ``run_study``; and those of the table the stage recorded."""
    cfg = app_cfg(experiment="ne39_cct")
    seen = _parsed(monkeypatch)
    c = cfg.cct
    stage_system = build_system(cfg.system)
    expected = study.study_settings(c.tol, c.t_range, stage_system.D, c.model)
    # the same decimal literals of the config, not computed values: exact comparison
    assert seen["settings"] == expected
    assert seen["settings"]["model"] == "models/ne39_transient"
    assert seen["model"] == ("model", c.model)
    assert (seen["n"], seen["points"]) == (c.cases, c.curve_points)
    np.testing.assert_array_equal(seen["system"].D, stage_system.D)
    np.testing.assert_allclose(seen["system"].equilibrium, stage_system.equilibrium,
                               rtol=0, atol=1e-12)  # the same power flow, solved twice
    recorded = REPO_ROOT / "paper_figures" / "metrics" / "ne39_cct" / "cct_cases.json"
    if recorded.is_file():  # the README's table: a run of the defaults resumes it, no case redone
        assert json.loads(recorded.read_text())["settings"] == seen["settings"]
    assert (REPO_ROOT / seen["settings"]["model"]).is_dir()


def test_a_retrained_model_or_another_engine_starts_the_table_afresh(tmp_path, monkeypatch):
    """The table's key holds the model's file hash and Algorithm 1's default engine: a
    rerun after either changed recomputes every case instead of resuming stale ones."""
    import shutil

    from zubov_exp.solvers import choices

    folder = tmp_path / "model"
    shutil.copytree(REPO_ROOT / "models" / "vdp", folder)
    key = study.study_settings(0.05, (0.9, 1.2), 100.0, str(folder))
    assert key == study.study_settings(0.05, (0.9, 1.2), 100.0, str(folder))
    pt = next(folder.rglob("model.pt"))
    pt.write_bytes(pt.read_bytes() + b"\0")  # the same folder, other weights
    assert study.study_settings(0.05, (0.9, 1.2), 100.0, str(folder)) != key
    pt.write_bytes(pt.read_bytes()[:-1])
    assert study.study_settings(0.05, (0.9, 1.2), 100.0, str(folder)) == key
    monkeypatch.setitem(choices.SOLVERS, "auto", choices.SolverChoice("dopri5", 1e-8, 1e-10))
    assert study.study_settings(0.05, (0.9, 1.2), 100.0, str(folder)) != key


def test_study_model_option_still_overrides(monkeypatch):
    seen = _parsed(monkeypatch, "--model", "models/ne39")
    assert seen["settings"]["model"] == "models/ne39" and seen["model"] == ("model", "models/ne39")
    assert _parsed(monkeypatch, "--model", "")["model"] is None


def test_nan_cct_is_logged_and_written_with_its_reason(tmp_path):
    """Bus 30 (time-domain CCT about 0.85 s) on clearing times 0.9-1.2 s: time domain and
    Algorithm 1 find it unstable at the first clearing time, and so does the plain
    ``models/ne39``, whose region the states at clearing have left (outside it, unstable).
    Each NaN says so in the log line, in the table's ``why`` and in the batch's."""
    import torch

    torch.set_num_threads(1)
    system = zx.load_system("ne39")
    settings = study.study_settings(0.05, (0.9, 1.2), system.D, "models/ne39")
    lines = []
    table = study.run_study(system, zx.load_model(REPO_ROOT / "models" / "ne39"), settings,
                            tmp_path / "cct.json", None, n_cases=1, echo=lines.append)
    row = table["cases"][0]
    assert row["case"] == "30"
    for method in study.METHODS:
        assert np.isnan(row[method]["cct"])
    assert row["time_domain"]["status"] == row["zubov"]["status"] == "unstable_at_start"
    assert row["nn"]["status"] == "unstable_at_start"
    assert "already unstable at the first clearing time tried, 0.9 s: a pole slip" in (
        row["time_domain"]["why"])
    assert "Algorithm 1 stopped with POLE_SLIP" in row["zubov"]["why"]
    n_judged = row["nn"]["n_runs"]
    assert row["nn"]["why"] == (
        "already unstable at the first clearing time tried, 0.9 s: V_NN >= 0.99 there; "
        f"all {n_judged} states at clearing judged lay outside the model's region, "
        "which counts them unstable")
    (line,) = [ln for ln in lines if ln.strip().startswith("30:")]
    for method in study.METHODS:
        assert f"{method} nan s ({row[method]['why']}; " in line, line
    assert table["nn_batch"]["why"] == {"30": row["nn"]["why"]}
    written = json.loads((tmp_path / "cct.json").read_text())
    assert written["cases"][0]["nn"]["why"] == row["nn"]["why"]


def test_nan_reason_of_an_undecided_run_and_of_a_found_cct():
    ne39 = zx.load_system("ne39")
    res = zx.critical_clearing_time(ne39, 16, t_range=(0.05, 1.0), t_max=0.5)
    assert res.status == "undecided"
    assert study.nan_reason(res) == ("a time-domain run stayed undecided (cleared at 0.05 s): "
                                     "neither a return to equilibrium nor a pole slip by t_max")
    ok = zx.critical_clearing_time(ne39, 31, method="nn", model="models/ne39_transient",
                                   tol=1e-3, t_range=(0.05, 1.0))  # its region holds them
    assert ok.status == "ok" and study.nan_reason(ok) is None


@pytest.mark.parametrize("status", ["stable_at_end", "unstable_at_start"])
def test_nan_reason_without_search_details(status):
    """A result with no recorded search (details empty) still names the range end."""
    from zubov_exp.transient.cct import CCTResult

    res = CCTResult(float("nan"), (0.1, 0.7), status, "time_domain", 30, None, 1e-3, 0, 0, 0.0)
    why = study.nan_reason(res)
    assert why.startswith("no switch in t_range" if status == "stable_at_end"
                          else "already unstable"), why
    assert ("0.7 s" if status == "stable_at_end" else "0.1 s") in why
