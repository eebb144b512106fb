"""``python -m zubov_exp``: every user error is one line and exit 2, Hydra's included; --help
lists the experiments and the main keys."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest
from hydra import compose, initialize_config_dir

from zubov_exp.__main__ import USER_ERROR, describe_error, experiments_help
from zubov_exp.paths import CONF_DIR, REPO_ROOT

EXPERIMENTS = sorted(p.stem for p in (CONF_DIR / "experiment").glob("*.yaml"))


def _cli(*args, **env):
    full = {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "ZUBOV_DEBUG")}
    return subprocess.run([sys.executable, "-m", "zubov_exp", *args], capture_output=True,
                          text=True, cwd=REPO_ROOT, env={**full, **env}, timeout=180)


def _compose_error(*overrides):
    from zubov_exp.config import register

    register()
    with pytest.raises(Exception) as info:
        with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
            compose("config", overrides=["+experiment=vdp", *overrides])
    return describe_error(info.value)


@pytest.mark.parametrize("override, expected", [
    ("zubov.MM=3", "unknown key 'zubov.MM'; expected one of [M, alpha, delta_I]"),
    ("system.muu=2", "unknown key 'system.muu'; expected one of [_target_, mu, box]"),
    ("system=vdpp", "unknown system 'vdpp'; expected one of "
                    f"[{', '.join(sorted(p.stem for p in (CONF_DIR / 'system').glob('*.yaml')))}]"),
    ("solver=rk99", "unknown solver 'rk99'; expected one of "
                    f"[{', '.join(sorted(p.stem for p in (CONF_DIR / 'solver').glob('*.yaml')))}]"),
    ("zubov.M=[1", "cannot parse override 'zubov.M=[1': "),
    ("sampler.n=many", "bad value for 'sampler.n': Value 'many' of type 'str' could not be "
                       "converted to Integer"),
])
def test_hydra_errors_become_one_line_naming_the_key(override, expected):
    msg = _compose_error(override)
    assert msg.startswith(expected), msg
    assert "\n" not in msg and "HYDRA_FULL_ERROR" not in msg and "append" not in msg


def test_unknown_experiment_lists_every_experiment():
    msg = _compose_error("+experiment=nope")
    assert msg == f"unknown experiment 'nope'; expected one of [{', '.join(EXPERIMENTS)}]"


def test_a_bug_is_not_called_a_user_error():
    assert describe_error(KeyError("x")) is None


@pytest.mark.parametrize("args, must", [
    (["+experiment=vdp", "zubov.MM=3"], "unknown key 'zubov.MM'; expected one of [M, alpha, delta_I]"),
    (["+experiment=vdpp"], "unknown experiment 'vdpp'"),
])  # the app's own range checks (exit 2, one line): tests/test_app.py
def test_cli_user_errors_exit_2_with_one_line(args, must):
    p = _cli(*args)
    assert p.returncode == USER_ERROR == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert lines == [lines[0]] and lines[0].startswith("zubov_exp: error: "), p.stderr
    assert must in lines[0]
    assert "HYDRA_FULL_ERROR" not in p.stderr and "Traceback" not in p.stderr


def test_debug_switch_shows_the_traceback():
    p = _cli("+experiment=vdp", "zubov.MM=3", ZUBOV_DEBUG="1")
    assert p.returncode != 0
    assert "Traceback" in p.stderr and "ConfigCompositionException" in p.stderr


def test_help_lists_experiments_and_main_keys():
    p = _cli("--help")
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    for name in EXPERIMENTS:  # each with the start of its comment
        assert any(ln.split()[:1] == [name] and len(ln.split()) > 2 for ln in lines), name
    for key in ("zubov.M=200.0", "sampler.n=3000", "paths.figures=", "tracking.enabled=", "+profile=small"):
        assert key in p.stdout, key
    assert "Powered by Hydra" not in p.stdout and len(lines) < 60


@pytest.mark.slow
def test_help_shows_an_experiments_values():
    p = _cli("+experiment=ne39_ivalues", "--help")
    assert p.returncode == 0, p.stderr
    assert "zubov.M=250.0" in p.stdout and "sampler.n=6000" in p.stdout


def test_experiments_help_reads_the_first_sentence():
    text = experiments_help()
    line = next(ln for ln in text.splitlines() if "ne39_damping" in ln)
    assert re.match(r"  ne39_damping +How the stable fraction of R depends on the damping D ", line)
    assert line.endswith(("(the paper gives none).", "...")) and len(line) <= 100
    starts = {re.match(r"  \S+ +", ln).end() for ln in text.splitlines()}
    assert len(starts) == 1  # one column for the sentences, past the longest name
    assert len(text.splitlines()) == len(EXPERIMENTS)


# --- what to type instead (issue 23, item 6) -------------------------------------------------

def _one_error_line(p, tmp_path):
    """rc 2, exactly one ``zubov_exp: error:`` line and nothing else on stderr, nothing
    written under the outputs folder (``tmp_path / "out"``): the error's text."""
    assert p.returncode == USER_ERROR, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("zubov_exp: error: "), p.stderr
    assert "Traceback" not in p.stderr and "HYDRA_FULL_ERROR" not in p.stderr
    assert not (tmp_path / "out").exists()
    return lines[0].removeprefix("zubov_exp: error: ")


@pytest.mark.parametrize("args", [[], ["zubov.M=100"], ["-m", "zubov.M=100,200"]])
def test_no_experiment_prints_the_usage_and_runs_nothing(args, tmp_path):
    # without +experiment the app would run config.yaml's placeholder experiment "default"
    p = _cli(*args, f"paths.outputs={tmp_path}/out", f"paths.figures={tmp_path}/fig")
    assert p.returncode == USER_ERROR, p.stderr
    text = p.stderr
    assert text.startswith("usage: python -m zubov_exp +experiment=NAME")
    listed = re.findall(r"[A-Za-z0-9_]+", text.partition("NAME:")[2].partition("python -m")[0])
    assert sorted(listed, key=str.lower) == sorted(EXPERIMENTS, key=str.lower)
    assert "--help" in text
    assert text.strip().splitlines()[-1].startswith("zubov_exp: error: no experiment given")
    assert "+experiment=vdp" in text.strip().splitlines()[-1]
    assert len(text.splitlines()) < 10 and p.stdout == ""
    assert not (tmp_path / "out").exists() and not (tmp_path / "fig").exists()
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("args", [["--help"], ["--cfg", "job"], ["--hydra-help"]])
def test_information_flags_need_no_experiment(args):
    p = _cli(*args)
    assert p.returncode == 0, p.stderr
    assert "usage: python -m zubov_exp +experiment=NAME [key=value" not in p.stderr


@pytest.mark.parametrize("group, value", [("experiment", "vdp"), ("profile", "small")])
def test_group_without_plus_suggests_the_plus(group, value, tmp_path):
    args = [f"{group}=vdp" if group == "experiment" else "+experiment=vdp", f"{group}={value}"]
    msg = _one_error_line(_cli(*dict.fromkeys(args), f"paths.outputs={tmp_path}/out"), tmp_path)
    assert msg.startswith(f"{group}={value}: "), msg
    assert msg.endswith(f"did you mean +{group}={value}?"), msg
    assert "Could not override" not in msg


def test_scalar_for_the_sampling_box_says_the_list_to_type(tmp_path):
    from zubov_exp import load_system

    vdp = load_system("vdp")
    for key, corner in [("sampler.low", vdp.region.low), ("sampler.high", vdp.region.high)]:
        msg = _one_error_line(_cli("+experiment=vdp", f"{key}=3", f"paths.outputs={tmp_path}/out"),
                              tmp_path)
        example = "[" + ",".join(f"{v:g}" for v in corner) + "]"
        assert msg.startswith(f"{key} must be a list of {vdp.dim} numbers for system vdp, got 3; "
                              f"e.g. {key}={example}"), msg
        assert "ListConfig" not in msg


def test_scalar_for_another_list_key_says_the_brackets():
    msg = _compose_error("stages=ivalues")
    assert msg == "stages must be a list, got 'ivalues'; e.g. stages=[ivalues]"
