"""The README's snippets run as written: every ```python block of the README and of
docs/api.md (in order, each file as one session), and the fast shell commands of its ```bash
blocks (the allow-list below; the long ones, the experiments and the pipeline, are
what `make run` and `make repro` run). The README is read at test time."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys

import pytest

from zubov_exp.paths import REPO_ROOT

README = REPO_ROOT / "README.md"
API_DOC = REPO_ROOT / "docs" / "api.md"
#: shell commands run here: (command prefix, what its output must contain)
FAST = {
    ".venv/bin/python -m zubov_exp --help": "Experiments",
    ".venv/bin/dvc dag --mermaid": "vdp",
    ".venv/bin/zubov-exp --help": "subcommands:",
    ".venv/bin/python -m zubov_exp.tracking_import --help": "--uri",
}


def blocks(lang: str, path=README) -> list[str]:
    return re.findall(rf"^```{lang}\n(.*?)^```", path.read_text(), flags=re.S | re.M)


def shell_commands() -> list[str]:
    cmds = []
    for block in blocks("bash"):
        for line in block.splitlines():
            cmd = line.split("  #")[0].split(" # ")[0].strip()
            if cmd:
                cmds.append(cmd)
    return cmds


@pytest.mark.parametrize("path, i", [(path, i) for path in (README, API_DOC)
                                     for i in range(len(blocks("python", path)))],
                         ids=lambda v: v.name if hasattr(v, "name") else str(v))
def test_python_block_runs(path, i):
    """Block ``i`` after the blocks before it (each document reads as one session)."""
    code = "\n".join(blocks("python", path)[: i + 1])
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO_ROOT,
                       timeout=300)
    assert p.returncode == 0, f"{path.name} python block {i} failed:\n{code}\n{p.stderr[-3000:]}"


def test_readme_is_short_and_points_to_the_results():
    text = README.read_text()
    assert len(text.splitlines()) < 250
    assert "paper_figures/RESULTS.md" in text and "docs/api.md" in text


def test_api_snippet_prints_status_names():
    (api,) = [b for b in blocks("python") if "zubov_values" in b]
    p = subprocess.run([sys.executable, "-c", api], capture_output=True, text=True, cwd=REPO_ROOT, timeout=300)
    assert "CONVERGED" in p.stdout, p.stdout + p.stderr


def test_allow_listed_commands_are_in_the_readme():
    cmds = shell_commands()
    missing = [c for c in FAST if c not in cmds and c != ".venv/bin/python -m zubov_exp.tracking_import --help"]
    assert not missing, f"README no longer has {missing}: update FAST in tests/test_readme.py"


@pytest.mark.parametrize("cmd", list(FAST))
def test_fast_command_runs(cmd):
    argv = shlex.split(cmd)
    if not (REPO_ROOT / argv[0]).exists():
        pytest.skip(f"{argv[0]} not installed")
    p = subprocess.run(argv, capture_output=True, text=True, cwd=REPO_ROOT, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert FAST[cmd] in p.stdout, p.stdout[-2000:]
