"""Conf files set only keys their code reads (issue 28: unread keys)."""

from __future__ import annotations

import yaml
from hydra import compose, initialize_config_dir

from zubov_exp.config import register
from zubov_exp.paths import CONF_DIR


def test_the_scipy_solver_conf_sets_no_device():
    """The reference solver (scipy's solve_ivp, zubov_exp.solvers.reference) runs on the CPU and
    is never passed solver.device: its conf file leaves the key to the schema's default."""
    assert "device" not in yaml.safe_load((CONF_DIR / "solver" / "scipy.yaml").read_text())
    register()
    with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=["+experiment=vdp", "solver=scipy"])
    assert cfg.solver.name == "scipy" and cfg.solver.device == "cpu"
