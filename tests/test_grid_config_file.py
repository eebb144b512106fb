"""Adding a grid is one config file (issue 24, acceptance): a SwingGrid YAML written into a
temporary folder, nothing else, gives the system, its equilibrium, a stable linearisation,
faults and a time-domain CCT, through the API and through the Hydra app's ``--config-dir``."""

from __future__ import annotations

import json

import numpy as np
import pytest

import zubov_exp as zx
from tests.conftest import app_command_line
from zubov_exp.paths import CONF_DIR

#: wscc9's config under another name and with another damping (D = 2 H * 2 1/s, so that
#: the post-fault runs settle fast), as a user would write it for an own grid.
MYGRID = (CONF_DIR / "system" / "wscc9.yaml").read_text().replace(
    "name: wscc9", "name: mygrid").replace("D_missing: 0.5", "D_missing: 2.0")
#: the time-domain CCT search of the tests: a fault at bus 7, a coarse bracket
BUS, KW = 7, {"tol": 1e-2, "t_range": (0.01, 1.0)}


@pytest.fixture
def conf(tmp_path):
    """A user's config folder holding one file, ``system/mygrid.yaml``."""
    path = tmp_path / "my_conf" / "system" / "mygrid.yaml"
    path.parent.mkdir(parents=True)
    path.write_text(MYGRID)
    return path.parents[1]


def test_a_grid_from_one_yaml_file(conf):
    """``zx.load_system(path)`` builds it: |f(x_e)| <= 1e-10, one zero eigenvalue (the
    common angle shift) and every other real part negative; the same f as the shipped
    config with the same damping (the same arithmetic: exactly); a time-domain CCT; a fault
    cleared by tripping a line; buses named by their numbers in its case."""
    from zubov_exp.transient import post_fault_system

    assert "mygrid" not in {p.stem for p in (CONF_DIR / "system").glob("*.yaml")}
    s = zx.load_system(conf / "system" / "mygrid.yaml")
    assert (s.name, s.dim, s.n_machines) == ("mygrid", 6, 3)
    assert np.abs(s.f(s.equilibrium[None])[0]).max() <= 1e-10
    ev = np.linalg.eigvals(s.jacobian(s.equilibrium))
    ev = ev[np.argsort(-ev.real)]
    assert abs(ev[0]) <= 1e-8 and ev[1:].real.max() < -1e-3
    np.testing.assert_allclose(s.D, 2.0 * 2.0 * s.H, rtol=1e-14)
    shipped = zx.load_system("wscc9", D_missing=2.0)
    x = s.equilibrium + np.random.default_rng(0).uniform(-1.0, 1.0, (20, 6))
    np.testing.assert_array_equal(s.equilibrium, shipped.equilibrium)
    np.testing.assert_array_equal(s.f(x), shipped.f(x))
    res = zx.critical_clearing_time(s, BUS, **KW)
    assert res.status == "ok" and res.bracket[1] - res.bracket[0] <= KW["tol"]
    assert 0.01 < res.bracket[0] < res.bracket[1] < 1.0
    tripped = post_fault_system(s, (7, 8), stability="no_slip")
    assert tripped.tripped_line == (7, 8)
    assert np.abs(tripped.f(tripped.equilibrium[None])).max() <= 1e-10
    with pytest.raises(ValueError, match="mygrid fault: bus must be one of the case's bus numbers"):
        zx.critical_clearing_time(s, 39, **KW)


@pytest.mark.slow  # Hydra's run, Algorithm 1's kernel loaded, two figures: over 3 s here
def test_the_app_runs_the_cct_stage_on_a_grid_from_a_user_config_folder(conf, tmp_path,
                                                                       monkeypatch):
    """``python -m zubov_exp --config-dir my_conf system=mygrid ...`` (in this process): the
    cct stage runs time_domain and zubov on it and writes the grid's table and figures under
    the experiment's name."""
    from zubov_exp.__main__ import main

    out = tmp_path / "fig"
    args = ["--config-dir", str(conf), "system=mygrid", "+experiment=ne39_cct", "name=mygrid_cct",
            "cct.model=null", f"cct.fault_cases=[{BUS}]", f"cct.figure_cases=[{BUS}]",
            f"cct.tol={KW['tol']}", "cct.t_range=[0.01,1.0]", "cct.curve_points=3",
            f"paths.outputs={tmp_path}/out", f"paths.figures={out}", "tracking.enabled=false",
            "progress=false"]
    with app_command_line(monkeypatch, args):
        main()
    table = json.loads((out / "metrics" / "mygrid_cct" / "cct_cases.json").read_text())
    (row,) = table["cases"]
    assert row["case"] == str(BUS) and row["nn"] is None and row["time_domain"]["status"] == "ok"
    lo, hi = row["time_domain"]["bracket"]
    assert 0.01 < lo < hi < 1.0 and hi - lo <= KW["tol"]
    # both brackets hold the switch and are at most tol wide: their midpoints lie within tol
    assert row["zubov"]["status"] == "ok" and row["zubov_error_ms"] <= KW["tol"] * 1e3
    assert sorted(p.name for p in out.glob("*.png")) == ["mygrid_cct_V.png", "mygrid_cct_bars.png"]
