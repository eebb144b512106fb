"""The package's imports, read from the source: no cycles, and the layering holds one way.

Layering (README, /work/shared/DESIGN.md): systems -> solvers -> data -> models -> app; the
figure and metric functions know no app; nothing below the app knows MLflow (``tracking``);
nothing imports the app but ``__main__``. Lazy imports inside functions count.
"""

from __future__ import annotations

import textwrap

import pytest
from import_graph import PACKAGE, closure, find_cycles, import_graph, module_files

P = PACKAGE + "."

#: cycles known today (issue 10 item 1), to be removed with them (strict: a fixed cycle fails
#: here until its entry goes). app.learning <-> app.stages is already gone (app/algorithm1.py).
KNOWN_CYCLES: dict[str, str] = {}  # models.io <-> models.composite removed (composite builds on io)

#: layer (a subpackage or a module, without the package prefix) -> what it must never import
FORBIDDEN = {
    "systems": ["solvers", "data", "models", "metrics", "plotting", "app", "tracking", "studies"],
    "solvers": ["data", "models", "metrics", "plotting", "app", "tracking", "studies"],
    "samplers": ["solvers", "data", "models", "app", "tracking", "studies"],
    "data": ["models", "metrics", "plotting", "app", "tracking", "studies"],
    "models": ["data", "app", "tracking", "studies"],
    "metrics": ["systems", "solvers", "data", "models", "plotting", "app", "tracking", "studies"],
    "plotting": ["app", "tracking", "studies"],
    "certify": ["app", "tracking", "studies"],
    "studies": ["app"],
    "tracking": ["app", "studies", "sweeps"],  # the app logs through it (sweeps.py builds on both)
}


def _in(module: str, part: str) -> bool:
    name = P + part
    return module == name or module.startswith(name + ".")


def _groups() -> list[str]:
    """Top-level subpackages and modules of the package, without the prefix."""
    return sorted({m[len(P):].split(".")[0] for m in module_files() if m != PACKAGE})


# --- the helper itself, on a package written here ---------------------------------------------
def _write(root, files):
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))


def test_graph_reads_relative_lazy_and_from_imports(tmp_path):
    _write(tmp_path, {
        "pkg/__init__.py": "from pkg.a import f\n",
        "pkg/a.py": "from . import b\nimport numpy\n",
        "pkg/b.py": "def g():\n    from .sub.c import h\n    return h\n",
        "pkg/sub/__init__.py": "",
        "pkg/sub/c.py": "from ..a import f\nfrom pkg.sub import d\n",
        "pkg/sub/d.py": "import pkg.b as bb\n",
    })
    g = import_graph(tmp_path, "pkg")
    assert g["pkg"] == {"pkg.a"}
    assert g["pkg.a"] == {"pkg.b"}  # numpy is outside the package
    assert g["pkg.b"] == {"pkg.sub.c"}  # the import inside a function counts
    assert g["pkg.sub.c"] == {"pkg.a", "pkg.sub.d"}
    assert g["pkg.sub.d"] == {"pkg.b"}
    cycles = find_cycles(g)
    assert len(cycles) == 1, cycles
    cyc = cycles[0]
    assert cyc[0] == cyc[-1] and set(cyc) == {"pkg.a", "pkg.b", "pkg.sub.c"}
    # importing pkg.sub.d runs pkg/__init__ and pkg/sub/__init__ too, and what they import
    assert closure(["pkg.sub.d"], g) == {"pkg", "pkg.a", "pkg.b", "pkg.sub", "pkg.sub.c", "pkg.sub.d"}


def test_graph_without_cycles_has_none(tmp_path):
    _write(tmp_path, {"pkg/__init__.py": "", "pkg/a.py": "from pkg import b\n", "pkg/b.py": "x = 1\n"})
    assert find_cycles(import_graph(tmp_path, "pkg")) == []


# --- the package -------------------------------------------------------------------------------
def _params():
    out = []
    for group in _groups():
        marks = ()
        if group in KNOWN_CYCLES:
            marks = pytest.mark.xfail(strict=True, reason=f"known cycle {KNOWN_CYCLES[group]}")
        out.append(pytest.param(group, marks=marks, id=group))
    return out


@pytest.mark.parametrize("group", _params())
def test_no_import_cycle(group):
    cycles = [c for c in find_cycles(import_graph()) if any(_in(m, group) for m in c)]
    assert not cycles, f"import cycle(s) through {P}{group}: " + "; ".join(" -> ".join(c) for c in cycles)


def test_every_module_is_in_a_cycle_group():
    """The cycle test's groups cover every module (so no cycle goes unchecked)."""
    groups = _groups()
    assert all(any(_in(m, g) for g in groups) for m in module_files() if m != PACKAGE)


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_layering(layer):
    g = import_graph()
    modules = [m for m in g if _in(m, layer)]
    if not modules:
        pytest.skip(f"no {P}{layer} in the package")
    bad = sorted(f"{m} imports {t}" for m in modules for t in g[m]
                 for f in FORBIDDEN[layer] if _in(t, f))
    assert not bad, f"{P}{layer} must not import {FORBIDDEN[layer]}: " + "; ".join(bad)


#: the entry layer: the only modules outside the app that may import it
ENTRY = (P + "__main__", P + "sweeps")  # sweeps: the Hydra callback runs a sweep's prepare stages


def test_nothing_imports_the_app_but_the_entry_layer():
    g = import_graph()
    bad = sorted(f"{m} imports {t}" for m, ts in g.items() for t in ts
                 if _in(t, "app") and not _in(m, "app") and m not in ENTRY)
    assert not bad, f"only {ENTRY} may import the app: " + "; ".join(bad)
