"""Shared fixtures: small systems with exact answers, and app configs composed by Hydra."""

from __future__ import annotations

import contextlib
import logging
import sys

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from zubov_exp.config import register
from zubov_exp.paths import CONF_DIR
from zubov_exp.systems.base import Box, System, xp_of

register()


class SpiralSink(System):
    """x' = A x with A = [[-1, w], [-w, -1]]: |x(t)|^2 = |x0|^2 e^{-2t} exactly, so with
    W = |x|^2 the Zubov integral is I(x) = |x|^2 / 2 and the tail after the stop is W(T)/2."""

    name = "spiral"

    def __init__(self, w: float = 2.0):
        self.w = w
        super().__init__(["x1", "x2"], np.zeros(2), Box([-2, -2], [2, 2]))

    def f(self, x):
        xp = xp_of(x)
        return xp.stack([-x[..., 0] + self.w * x[..., 1], -self.w * x[..., 0] - x[..., 1]], -1)


class BlowUp(System):
    """x' = x^2 - x: stable at 0, finite-time blow-up from x0 > 1 (at t = -ln(1 - 1/x0))."""

    name = "blowup"

    def __init__(self):
        super().__init__(["x"], np.zeros(1), Box([-1], [3]))

    def f(self, x):
        return x * x - x


class Center(System):
    """Harmonic oscillator: never converges, z grows like |x0|^2 t (for the time cap)."""

    name = "center"

    def __init__(self):
        super().__init__(["q", "p"], np.zeros(2), Box([-1, -1], [1, 1]))

    def f(self, x):
        xp = xp_of(x)
        return xp.stack([x[..., 1], -x[..., 0]], -1)


@pytest.fixture(scope="session")
def spiral():
    return SpiralSink()


@pytest.fixture(scope="session")
def vdp():
    from zubov_exp import load_system

    return load_system("vdp")


@pytest.fixture(scope="session")
def vdp_cycle(vdp):
    return vdp.limit_cycle()


@pytest.fixture
def app_cfg(tmp_path):
    """Compose ``+experiment=vdp`` shrunk for tests, writing into ``tmp_path``."""

    def make(*overrides: str, experiment: str = "vdp"):
        base = [
            f"+experiment={experiment}",
            f"paths.figures={tmp_path}/figures",
            f"paths.outputs={tmp_path}/outputs",
            f"tracking.uri=sqlite:///{tmp_path}/mlflow.db",
            "progress=false",
            "sampler.n=200",
            "levelcurves.n=41",
        ]
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            return compose(config_name="config", overrides=base + list(overrides))

    return make


@pytest.fixture(scope="module")
def small():
    """experiments/small/run.py (``make run``) as a module, one instance per test module (so
    that a test's monkeypatching stays in its module)."""
    import importlib.util

    from zubov_exp.paths import REPO_ROOT

    spec = importlib.util.spec_from_file_location("small_run", REPO_ROOT / "experiments/small/run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@contextlib.contextmanager
def app_command_line(monkeypatch, args):
    """``python -m zubov_exp ARGS`` for a ``main()`` called in the block: ``sys.argv`` set,
    Hydra's global state cleared and the root logger's handlers and level restored after it
    (Hydra configures logging for its run)."""
    from hydra.core.global_hydra import GlobalHydra

    monkeypatch.setattr(sys, "argv", ["zubov_exp", *args])
    monkeypatch.setenv("HYDRA_FULL_ERROR", "0")
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    try:
        yield
    finally:
        GlobalHydra.instance().clear()
        for h in root.handlers[:]:
            if h not in handlers:
                root.removeHandler(h)
                h.close()
        root.setLevel(level)
