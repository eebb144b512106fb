"""The import graph of ``src/zubov_exp``, read from the source (AST), nothing imported.

Every ``import`` and ``from ... import`` in a module counts, those inside functions
included (a lazy import is still a dependency), relative imports resolved. A node is a
dotted module name inside the package; ``from pkg import name`` points at ``pkg.name`` when
that is a module and at ``pkg`` otherwise.

- :func:`import_graph` -- ``{module: set of modules it imports}`` (explicit imports only)
- :func:`find_cycles` -- the strongly connected components with more than one module
  (or a module importing itself), each as a cycle path
- :func:`closure` -- every module (and so every file) that importing some modules can run:
  the imports, followed transitively, plus the ``__init__`` of each parent package, which
  Python executes first
"""

from __future__ import annotations

import ast
from functools import lru_cache
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "zubov_exp"


def module_files(src: Path = SRC, package: str = PACKAGE) -> dict[str, Path]:
    """``{dotted name: file}`` for every ``.py`` file of the package."""
    files = {}
    for path in sorted((src / package).rglob("*.py")):
        parts = list(path.relative_to(src).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        files[".".join(parts)] = path
    return files


def _is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def _resolve(module: str | None, level: int, current: str, is_pkg: bool) -> str:
    """The absolute name of ``from <level dots><module> import ...`` in ``current``."""
    if level == 0:
        return module or ""
    base = current.split(".")
    if not is_pkg:
        base = base[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def imports_of(name: str, path: Path, known: set[str]) -> set[str]:
    """The package modules that module ``name`` (file ``path``) imports anywhere in its body."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found: set[str] = set()

    def add(target: str) -> None:
        # the longest known prefix: ``import zubov_exp.solvers.rk`` -> zubov_exp.solvers.rk
        parts = target.split(".")
        for n in range(len(parts), 0, -1):
            cand = ".".join(parts[:n])
            if cand in known:
                found.add(cand)
                return

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(node.module, node.level, name, _is_package(path))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                if sub in known:
                    found.add(sub)
                else:
                    add(base)
    found.discard(name)
    return found


@lru_cache(maxsize=None)
def _graph(src: Path, package: str) -> dict[str, frozenset[str]]:
    files = module_files(src, package)
    known = set(files)
    return {n: frozenset(imports_of(n, p, known)) for n, p in files.items()}


def import_graph(src: Path = SRC, package: str = PACKAGE) -> dict[str, set[str]]:
    return {k: set(v) for k, v in _graph(src, package).items()}


def parents(name: str) -> list[str]:
    """The enclosing packages that Python initialises before ``name``."""
    parts = name.split(".")
    return [".".join(parts[:n]) for n in range(1, len(parts))]


def closure(roots, graph: dict[str, set[str]] | None = None) -> set[str]:
    """Every module that importing ``roots`` (dotted names) may execute."""
    graph = import_graph() if graph is None else graph
    seen: set[str] = set()
    todo = list(roots)
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        if m not in graph:
            raise KeyError(f"{m!r} is not a module of the package (expected one of {sorted(graph)})")
        seen.add(m)
        todo.extend(graph[m])
        todo.extend(parents(m))
    return seen


def closure_files(roots, src: Path = SRC, package: str = PACKAGE) -> set[Path]:
    files = module_files(src, package)
    return {files[m] for m in closure(roots, import_graph(src, package))}


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle path ``[a, b, ..., a]`` per strongly connected component that has a cycle."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []
    counter = [0]

    def strongconnect(v: str) -> None:  # Tarjan; the package is small, recursion is fine
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in graph:
                continue
            if w not in index:
                strongconnect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, ()):
                components.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strongconnect(v)
    return [_cycle_in(comp, graph) for comp in sorted(components)]


def _cycle_in(comp: list[str], graph: dict[str, set[str]]) -> list[str]:
    """A shortest cycle through the first module of a strongly connected component."""
    members = set(comp)
    start = comp[0]
    prev: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(prev[path[-1]])
                    return [start] + path[::-1][1:] + [start] if len(path) > 1 else [start, start]
                if w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"no cycle through {start} in {comp}")  # pragma: no cover
