"""``zubov-exp``: one command line, a subcommand per job (src/zubov_exp/cli.py)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from zubov_exp import cli
from zubov_exp.paths import REPO_ROOT


def _run(capsys, *args: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``zubov-exp ARGS`` run in this process."""
    try:
        code = cli.main(list(args))
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_the_entry_point_is_installed_with_the_package():
    """pyproject.toml declares it, so the venv's bin/ has it (the Makefile reinstalls when
    pyproject.toml changes)."""
    text = (REPO_ROOT / "pyproject.toml").read_text()
    assert 'zubov-exp = "zubov_exp.cli:main"' in text
    script = Path(sys.executable).parent / "zubov-exp"
    if not script.exists():
        pytest.skip(f"{script} not installed (an install older than the entry point)")
    p = subprocess.run([str(script), "--help"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "subcommands:" in p.stdout


def test_help_lists_every_subcommand_and_study(capsys):
    code, out, _ = _run(capsys, "--help")
    assert code == 0
    for name in [*cli.SUBCOMMANDS, *cli.STUDIES]:
        assert name in out, name


def test_no_subcommand_is_a_usage_error(capsys):
    code, out, _ = _run(capsys)
    assert code == 2 and "subcommands:" in out


@pytest.mark.parametrize("args, expected", [
    (["prdict"], "unknown subcommand 'prdict'; expected one of [run, predict"),
    (["study", "treshold"], "unknown study 'treshold'; expected one of [threshold"),
])
def test_unknown_names_are_one_line_naming_them(args, expected, capsys):
    code, _, err = _run(capsys, *args)
    assert code == 2 and err.count("\n") == 1 and expected in err, err


@pytest.mark.parametrize("args, expected", [
    (["predict", "--help"], "usage: python -m zubov_exp.predict"),
    (["study", "threshold", "--help"], "--split"),
    (["results", "--help"], "--metrics"),
])
def test_a_subcommand_takes_its_modules_arguments(args, expected, capsys):
    with pytest.raises(SystemExit) as exc:  # argparse's --help
        cli.main(args)
    assert exc.value.code == 0 and expected in capsys.readouterr().out


def test_every_subcommand_and_study_resolves_to_a_function():
    for name in cli.SUBCOMMANDS:
        if name == "study":
            continue
        _, fn, rest = cli.resolve([name, "x"])
        assert callable(fn) and rest == ["x"]
    for study in cli.STUDIES:
        label, fn, _ = cli.resolve(["study", study])
        assert callable(fn) and label == f"study {study}"


def test_interrupt_is_one_line_and_exit_130(monkeypatch, capsys):
    def interrupted(argv):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "resolve", lambda argv: ("results", interrupted, []))
    assert cli.main(["results"]) == 130
    err = capsys.readouterr().err
    assert err == "zubov-exp results: interrupted; what it had finished is kept\n"


def test_exit_code_of_the_subcommand_is_passed_on(monkeypatch):
    monkeypatch.setattr(cli, "resolve", lambda argv: ("predict", lambda a: 2, []))
    assert cli.main(["predict"]) == 2
    monkeypatch.setattr(cli, "resolve", lambda argv: ("study x", lambda a: {"n": 1}, []))
    assert cli.main(["study", "x"]) == 0
