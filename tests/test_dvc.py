"""The DVC pipeline definition (dvc.yaml) agrees with the app, the configs and the README.

Each ``python -m zubov_exp ...`` command of a stage is composed with Hydra (sweeps expanded),
and the outputs that the app's stages write for that config (figure and metrics names) are
checked against the stage's ``outs``; every conf file it composes must be declared.

A stage's code deps are exactly the files of ``src/zubov_exp`` that its commands can run: the
import closure (``tests/import_graph.py``) of the entry module (``zubov_exp.__main__`` or the
``-m zubov_exp.studies.NAME`` module), of the module of each app stage function that the
composed ``cfg.stages`` selects (through the app's stage registry, :data:`REGISTRY`), and of
the system class named by each ``system._target_`` it composes. Importing ``app.main`` imports
every stage module (to fill the registry); those imports are cut, so a change in one stage's
module stales only the stages that run it. dvc.yaml declares that closure compactly
(:func:`stage_deps`): a subpackage (``src/zubov_exp/solvers``) is one directory dep, a top-level
module one file. The cost: an edit to any file of a subpackage stales every stage that runs any
file of it (a stage that runs only ``app/cct.py`` also reruns after an edit to ``app/dags.py``);
the gain: a person can read dvc.yaml (about 15 code deps a stage instead of 40).
``python tests/test_dvc.py`` rewrites the ``src/zubov_exp`` entries of every stage's deps in
dvc.yaml to that list.
"""

from __future__ import annotations

import fnmatch
import importlib
import importlib.util
import itertools
import pkgutil
import re
import shlex
import shutil
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import pytest
import yaml
from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser
from import_graph import closure, import_graph, module_files

from zubov_exp.config import STAGES
from zubov_exp.paths import CONF_DIR, REPO_ROOT

DVC_YAML = REPO_ROOT / "dvc.yaml"
FIG = "paper_figures"
#: the app's stage registry: module and ``{stage name: function}`` attribute
REGISTRY = ("zubov_exp.app.registry", "STAGE_FUNCTIONS")
SRC = "src/zubov_exp"
#: figures each app stage writes, ``{name}`` = the run name (app/stages.py, app/learning.py)
FIGURES = {
    "tanh": ["tanh"],
    "ivalues": ["{name}_ivalues"],
    "levelcurves": ["{name}_levelcurves"],
    "topology": ["{name}_topology"],
    "generate": ["{name}_V_histogram"],
    "train": ["{name}_learning_curves", "{name}_network"],
    "evaluate": ["{name}_error_hist_box"],
    "dags": ["{name}_dag_f", "{name}_dag_augmented"],
    "cct": ["{name}_V", "{name}_bars"],
}
#: evaluate also draws {name}_levelcurves_nn for these (every 2-D system config)
TWO_D_SYSTEMS = {p.stem for p in (REPO_ROOT / "conf" / "system").glob("*.yaml")
                 if len((yaml.safe_load(p.read_text()) or {}).get("states") or []) == 2} | {"vdp"}
ALGORITHM1 = {"ivalues", "levelcurves", "generate", "evaluate"}  # use sampler/ and solver/


@lru_cache(maxsize=1)
def pipeline() -> dict:
    if not DVC_YAML.exists():
        pytest.skip("no dvc.yaml")
    return yaml.safe_load(DVC_YAML.read_text())


def stages() -> dict:
    return pipeline()["stages"]


def _paths(entries) -> list[str]:
    out = []
    for e in entries or []:
        out.append(e if isinstance(e, str) else next(iter(e)))
    return out


def outs(stage: dict) -> list[str]:
    return _paths(stage.get("outs")) + _paths(stage.get("metrics")) + _paths(stage.get("plots"))


def cmds(stage: dict) -> list[str]:
    c = stage["cmd"]
    return [c] if isinstance(c, str) else list(c)


def params_files(stage: dict) -> dict[str, list[str] | None]:
    """``{file: keys or None (whole file)}``; bare keys belong to params.yaml."""
    files: dict[str, list[str] | None] = {}
    for p in stage.get("params") or []:
        if isinstance(p, dict):
            (f, keys), = p.items()
            files[f] = keys
        elif ":" in p:
            f, key = p.split(":", 1)
            files.setdefault(f, []).append(key)
        else:
            files.setdefault("params.yaml", []).append(p)
    return files


def all_outs() -> dict[str, str]:
    return {o: name for name, st in stages().items() for o in outs(st)}


def app_runs(stage: dict) -> list[tuple[list[str], bool]]:
    """The ``python -m zubov_exp`` commands of a stage: (overrides, multirun); a multirun's
    overrides start with its experiment's ``hydra.sweeper.params`` (the command line's own
    come after them and win for the same key, as in Hydra's basic sweeper)."""
    runs = []
    for c in cmds(stage):
        tok = shlex.split(c)
        if "zubov_exp" not in tok:
            continue
        rest = tok[tok.index("zubov_exp") + 1:]
        multirun = "-m" in rest or "--multirun" in rest
        overrides = [t for t in rest if t not in ("-m", "--multirun")]
        runs.append(((sweep_params(tuple(overrides)) if multirun else []) + overrides, multirun))
    return runs


@lru_cache(maxsize=None)
def sweep_params(overrides: tuple[str, ...]) -> list[str]:
    """The ``hydra.sweeper.params`` of the config ``overrides`` compose, as overrides."""
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides), return_hydra_config=True)
    return [f"{k}={v}" for k, v in (cfg.hydra.sweeper.params or {}).items()]


def expand(overrides: list[str]) -> list[list[str]]:
    """Hydra's basic sweeper: the cartesian product of the sweep overrides (a later override
    of a key replaces an earlier one)."""
    parsed = OverridesParser.create().parse_overrides(overrides)
    axes = {}
    for o in parsed:
        if o.is_sweep_override():
            key = o.get_key_element()
            axes[key] = [f"{key}={v}" for v in o.sweep_string_iterator()]
        else:
            axes[o.get_key_element()] = [o.input_line]
    return [list(c) for c in itertools.product(*axes.values())]


@lru_cache(maxsize=None)
def composed(overrides: tuple[str, ...]):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides), return_hydra_config=True)
    choices = dict(cfg.hydra.runtime.choices)
    return cfg.name, list(cfg.stages), choices, cfg.model.kind, cfg.system._target_


def experiment_of(overrides) -> str:
    exp = [o.split("=", 1)[1] for o in overrides if o.startswith("+experiment=")]
    assert len(exp) == 1, f"expected one +experiment=... in {overrides}"
    return exp[0]


def experiment_chain(name: str) -> list[str]:
    """The experiment file and the experiment files it extends (its plain defaults)."""
    chain, todo = [], [name]
    while todo:
        n = todo.pop()
        chain.append(n)
        data = yaml.safe_load((CONF_DIR / "experiment" / f"{n}.yaml").read_text()) or {}
        for d in data.get("defaults", []):
            if isinstance(d, str) and d != "_self_":
                todo.append(d)
    return chain


def app_members():
    """(stage name, overrides of one run, multirun) for every app run in dvc.yaml."""
    for sname, st in stages().items():
        for overrides, multirun in app_runs(st):
            for member in expand(overrides):
                yield sname, tuple(member), multirun


# --- code deps: the import closure of what a stage runs ----------------------------------------
@lru_cache(maxsize=1)
def stage_registry() -> dict:
    """``{app stage name: function}``, with every app module imported (they fill the registry)."""
    import zubov_exp.app as app

    for info in pkgutil.walk_packages(app.__path__, app.__name__ + "."):
        importlib.import_module(info.name)
    return dict(getattr(importlib.import_module(REGISTRY[0]), REGISTRY[1]))


@lru_cache(maxsize=1)
def dispatch_cut_graph() -> dict[str, set[str]]:
    """The import graph without the dispatcher's imports of the stage modules: the modules
    that import the registry without defining a stage (``app.main``) import every stage
    module only so that the registry knows them; a run executes the selected ones."""
    graph = import_graph()
    hosts = {f.__module__ for f in stage_registry().values()}
    dispatchers = {m for m, targets in graph.items() if REGISTRY[0] in targets and m not in hosts}
    dispatchers |= {REGISTRY[0]} - hosts
    return {m: (t - hosts if m in dispatchers else set(t)) for m, t in graph.items()}


def _rel(path: Path) -> str:
    return path.relative_to(REPO_ROOT).as_posix()


def _system_module(target: str) -> str:
    module = target.rpartition(".")[0]
    assert module in module_files(), f"system._target_ {target!r} is not a class of the package"
    return module


def stage_code(sname: str) -> list[str]:
    """The files of src/zubov_exp that the commands of dvc.yaml stage ``sname`` can run."""
    st = stages()[sname]
    registry = stage_registry()
    roots: set[str] = set()
    for c in cmds(st):
        tok = shlex.split(c)
        if len(tok) >= 3 and tok[0].endswith("python") and tok[1] == "-m" and tok[2].startswith("zubov_exp"):
            roots.add("zubov_exp.__main__" if tok[2] == "zubov_exp" else tok[2])
        elif tok and tok[0].endswith("python"):
            pytest.fail(f"stage {sname}: run package modules with -m, not scripts: {c}")
    if "zubov_exp.__main__" in roots:  # Hydra instantiates the callbacks of every app run
        hydra_cfg = yaml.safe_load((REPO_ROOT / "conf" / "config.yaml").read_text()).get("hydra", {})
        for cb in (hydra_cfg.get("callbacks") or {}).values():
            roots.add(cb["_target_"].rpartition(".")[0])
    for _, run_stages, _, _, target in (composed(m) for n, m, _ in app_members() if n == sname):
        roots |= {registry[s].__module__ for s in run_stages} | {_system_module(target)}
    for f in params_files(st):  # a system built from its conf file (load_system) runs its class
        if f.startswith("conf/system/"):
            roots.add(_system_module(yaml.safe_load((REPO_ROOT / f).read_text())["_target_"]))
    files = module_files()
    return sorted(_rel(files[m]) for m in closure(roots, dispatch_cut_graph()))


def code_unit(path: str) -> str:
    """A file's dvc dep: ``src/zubov_exp/<subpackage>`` for a file in a subpackage, the file
    itself for a top-level module."""
    parts = path.split("/")
    return "/".join(parts[:3]) if len(parts) > 3 else path


def stage_deps(sname: str) -> list[str]:
    """The ``src/zubov_exp`` deps of dvc.yaml stage ``sname``: its code closure by unit."""
    return sorted({code_unit(f) for f in stage_code(sname)})


def code_deps(st: dict) -> list[str]:
    return [d for d in st.get("deps") or [] if d == SRC or d.startswith(SRC + "/")]


def test_code_deps_are_the_import_closure():
    problems = []
    for sname, st in stages().items():
        need, have = set(stage_deps(sname)), set(code_deps(st))
        missing, extra = sorted(need - have), sorted(have - need)
        if missing:
            problems.append(f"stage {sname} misses {missing}")
        if extra:
            problems.append(f"stage {sname} declares {extra}, which it does not run")
    assert not problems, "; ".join(problems) + " (`python tests/test_dvc.py` rewrites them)"


def test_a_stage_module_is_a_dep_only_of_the_stages_that_run_it():
    """The dispatch cut at work (and the registry read): with more than one stage module, a
    stage module's file is in a dvc stage's closure only if one of its stages runs there or
    another module that the stage runs imports it."""
    registry = stage_registry()
    hosts = {registry[s].__module__ for s in registry}
    if len(hosts) < 2:
        pytest.skip(f"all app stages live in one module ({hosts})")
    graph = dispatch_cut_graph()
    for sname in stages():
        runs = {registry[s].__module__ for n, m, _ in app_members() if n == sname for s in composed(m)[1]}
        files = set(stage_code(sname))
        for mod in hosts - runs:
            importers = {m for m in graph if mod in graph[m] and _rel(module_files()[m]) in files}
            path = _rel(module_files()[mod])
            assert importers or path not in files, f"stage {sname} runs none of {mod}'s stages but depends on {path}"


# ---------------------------------------------------------------------------------------------
def test_commands_name_existing_experiments_and_the_venv_python():
    for sname, st in stages().items():
        for c in cmds(st):
            tok = shlex.split(c)
            if any(t in ("python", "python3") for t in tok):
                pytest.fail(f"stage {sname}: call .venv/bin/python, not plain python (DVC keeps the "
                            f"caller's PATH): {c}")
            if tok and tok[0].endswith("python"):
                assert tok[0] == ".venv/bin/python", f"stage {sname}: {c}"
        for overrides, _ in app_runs(st):
            exp = experiment_of(overrides)
            assert (CONF_DIR / "experiment" / f"{exp}.yaml").exists(), f"stage {sname}: {exp}"


def test_deps_and_params_files_exist():
    produced = set(all_outs())
    for sname, st in stages().items():
        for d in st.get("deps") or []:
            assert (REPO_ROOT / d).exists() or d in produced, f"stage {sname}: dep {d} missing"
        for f, keys in params_files(st).items():
            path = REPO_ROOT / f
            assert path.exists(), f"stage {sname}: params file {f} missing"
            data = yaml.safe_load(path.read_text()) or {}
            for key in keys or []:  # a key DVC cannot find makes the stage always changed
                node = data
                for part in key.split("."):
                    assert isinstance(node, dict) and part in node, f"stage {sname}: {f}:{key}"
                    node = node[part]


def test_every_composed_conf_file_is_declared():
    """dvc repro does not compose Hydra configs: the stage must name each file it uses."""
    for sname, members, _ in app_members():
        st = stages()[sname]
        declared = set(params_files(st)) | set(st.get("deps") or [])
        name, run_stages, choices, _, _ = composed(members)
        need = {"conf/config.yaml", f"conf/system/{choices['system']}.yaml"}
        need |= {f"conf/experiment/{e}.yaml" for e in experiment_chain(choices["experiment"])}
        if ALGORITHM1 & set(run_stages):
            need |= {f"conf/sampler/{choices['sampler']}.yaml", f"conf/solver/{choices['solver']}.yaml"}
        if "train" in run_stages:
            need |= {f"conf/network/{choices['network']}.yaml", f"conf/trainer/{choices['trainer']}.yaml"}
        missing = need - declared
        assert not missing, f"stage {sname} ({' '.join(members)}) composes undeclared {sorted(missing)}"


def test_stage_names_are_known_to_the_app():
    for sname, members, _ in app_members():
        _, run_stages, _, _, _ = composed(members)
        unknown = set(run_stages) - set(STAGES)
        assert not unknown, f"stage {sname}: unknown app stages {sorted(unknown)}"


def _expected_figures(name, run_stages, choices, kind) -> set[str]:
    figs = set()
    for s in run_stages:
        figs |= {f"{FIG}/{f.format(name=name)}.png" for f in FIGURES.get(s, [])}
        if s == "evaluate" and choices["system"] in TWO_D_SYSTEMS:
            figs.add(f"{FIG}/{name}_levelcurves_nn.png")
        if s == "train" and kind == "classifier_regressor":
            figs.add(f"{FIG}/{name}_learning_curves_classifier.png")
    return figs


def is_removal(cmd: str) -> bool:
    """``rm ...`` or ``zubov-exp clean ...`` (a sweep's member figures)."""
    return cmd.startswith("rm ") or shlex.split(cmd)[1:4] == ["-m", "zubov_exp.cli", "clean"]


def test_outputs_match_what_the_app_writes():
    per_stage: dict[str, dict[str, set]] = {}
    for sname, members, multirun in app_members():
        st = stages()[sname]
        declared = set(outs(st))
        removed = [t for c in cmds(st) if is_removal(c) for t in shlex.split(c)[1:]
                   if t.startswith(f"{FIG}/")]
        name, run_stages, choices, kind, _ = composed(members)
        figs = _expected_figures(name, run_stages, choices, kind)
        if multirun:  # each member: its own metrics folder, its figures declared or removed
            assert f"{FIG}/metrics/{name}" in declared, f"stage {sname}: metrics of member {name}"
            for f in figs:
                assert f in declared or any(fnmatch.fnmatch(f, g) for g in removed), (
                    f"stage {sname}: member figure {f} neither declared nor removed")
        else:
            mets = {f"{FIG}/metrics/{name}/{s}.json" for s in run_stages}
            missing = (figs | mets) - declared
            assert not missing, f"stage {sname}: the app writes {sorted(missing)}, not declared"
        acc = per_stage.setdefault(sname, {"figs": set(), "names": set()})
        acc["figs"] |= figs
        acc["names"].add(name)
    for sname, acc in per_stage.items():  # nothing declared that no run writes
        st = stages()[sname]
        scripts = [c for c in cmds(st) if "zubov_exp" not in shlex.split(c) and not is_removal(c)]
        for o in outs(st):
            if o.endswith(".png") and not scripts:
                assert o in acc["figs"], f"stage {sname}: {o} is not written by its runs"
            if o.startswith(f"{FIG}/metrics/") and not scripts:
                assert o.split("/")[2] in acc["names"], f"stage {sname}: {o} has no run of that name"


STUDIES = "zubov_exp.studies."
#: study modules that write figures and tables of other stages' results, not a study JSON
#: study modules whose outputs are not one metrics/studies/<name>.json: the summaries, the
#: results document, the scaling study (its own folder, figures and models/wecc), the ANDES check
SUMMARIES = {"summarize_damping", "summarize_ablations", "headline", "results", "scaling", "andes_check"}


def study_modules(stage: dict) -> list[tuple[str, str]]:
    """``(module, result)`` of each study a stage runs: ``result`` is the module's name, or
    ``<name>_<E>`` when the command passes ``--experiment E`` (stage ``study_<result>``, JSON
    ``<result>.json``)."""
    found = []
    for c in cmds(stage):
        argv = shlex.split(c)
        if argv[1:2] == ["-m"] and argv[2].startswith(STUDIES):
            mod = argv[2][len(STUDIES):]
            exp = argv[argv.index("--experiment") + 1] if "--experiment" in argv else None
            found.append((mod, mod if exp is None else f"{mod}_{exp}"))
    return found


def test_study_stages_write_their_json_under_metrics_studies():
    found = 0
    for sname, st in stages().items():
        for mod, result in study_modules(st):
            assert importlib.util.find_spec(STUDIES + mod), f"stage {sname}: no module {STUDIES}{mod}"
            if mod in SUMMARIES:
                continue
            found += 1
            assert sname == f"study_{result}", f"stage {sname} runs {STUDIES}{mod}: name it study_{result}"
            assert outs(st) == [f"{FIG}/metrics/studies/{result}.json"], f"stage {sname}: outs {outs(st)}"
            produced_by = {o: n for n, s in stages().items() for o in outs(s)}
            reads = [d for d in st.get("deps") or [] if not d.startswith(SRC + "/")]
            assert reads and all(d in produced_by for d in reads), (
                f"stage {sname}: its data deps {reads} must be other stages' outputs")
    assert found, "no study stage in dvc.yaml"


def test_metrics_show_lists_the_headline_files_only():
    from zubov_exp.studies.headline import SOURCES, source

    st = stages()["headline"]
    want = sorted(f"{FIG}/metrics/headline/{n}.json" for n in SOURCES)
    assert sorted(outs(st)) == want
    assert sorted(_paths(pipeline().get("metrics"))) == want
    reads = {source(Path(FIG) / "metrics", rel).as_posix() for keys in SOURCES.values() for rel, _ in keys.values()}
    assert reads == set(st["deps"]) - set(code_deps(st)), "headline must depend on exactly what it reads"


def test_sweep_summary_depends_on_every_member():
    st = stages().get("ablations_summary")
    if st is None:
        pytest.skip("no ablations_summary stage")
    members = {o for n, s in stages().items() if n.startswith("ablation_") for o in outs(s)}
    assert members and members <= set(st["deps"])


def test_outs_unique_nested_nowhere_and_figures_in_paper_figures():
    seen: dict[str, str] = {}
    for sname, st in stages().items():
        for o in outs(st):
            assert o not in seen, f"{o} is an output of both {seen[o]} and {sname}"
            seen[o] = sname
            if o.endswith(".png"):
                assert o.startswith(f"{FIG}/"), f"stage {sname}: figure {o} outside {FIG}/"
            assert not re.search(r"\d{4}-\d{2}-\d{2}", o), f"timestamped out {o}"
            entry = next(e for e in (st.get("outs") or []) if (e if isinstance(e, str) else next(iter(e))) == o)
            assert isinstance(entry, dict) and entry[o].get("cache") is False, (
                f"stage {sname}: {o} needs cache: false (committed to git)")
    paths = sorted(seen)
    for a, b in zip(paths, paths[1:]):
        assert not b.startswith(a + "/"), f"{b} lies inside another output {a}"
    for key in ("metrics", "plots"):
        for p in _paths(pipeline().get(key)):
            assert p in seen, f"top-level {key} entry {p} is no stage output"


#: screenshots of the MLflow UI, made by experiments/mlflow_screenshots.py with a browser (not a
#: pipeline stage: they show the UI, not a result); they must exist, being committed
SCREENSHOTS = {"paper_figures/mlflow_runs.png", "paper_figures/mlflow_compare.png",
               "paper_figures/mlflow_optuna_compare.png"}


#: the documents that show figures: paths relative to the repo root (README.md), to docs/
#: (../paper_figures/...) or to paper_figures/ itself (RESULTS.md)
DOCUMENTS = {"README.md": "", "docs/api.md": "", "docs/app.md": "", "paper_figures/RESULTS.md": "paper_figures/"}


def test_documented_figures_are_pipeline_outputs():
    figs = set()
    for doc, base in DOCUMENTS.items():
        text = (REPO_ROOT / doc).read_text()
        figs |= set(re.findall(r"(?<![\w/])(?:\.\./)?(paper_figures/[A-Za-z0-9_.\-/]+?\.png)", text))
        if base:
            figs |= {base + f for f in re.findall(r"\]\(([A-Za-z0-9_.\-]+\.png)\)", text)}
    assert figs, f"the documents {list(DOCUMENTS)} name no paper_figures/*.png"
    missing = figs - set(all_outs()) - SCREENSHOTS
    assert not missing, f"the documents show figures no DVC stage produces: {sorted(missing)}"
    absent = [f for f in SCREENSHOTS & figs if not (REPO_ROOT / f).is_file()]
    assert not absent, f"the documents show screenshots that are not committed: {absent}"


def test_dvc_dag():
    if not (REPO_ROOT / ".dvc").is_dir():
        pytest.skip("no .dvc folder (run `dvc init` first)")
    dvc = Path(sys.executable).parent / "dvc"
    exe = str(dvc) if dvc.exists() else shutil.which("dvc")
    if exe is None:
        pytest.skip("dvc is not installed")
    res = subprocess.run([exe, "dag"], cwd=REPO_ROOT, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    for name in stages():
        assert name in res.stdout


def rewrite_code_deps(text: str) -> str:
    """dvc.yaml with each stage's ``src/zubov_exp`` deps replaced by :func:`stage_deps` (the
    other deps kept, after the code), comments and layout untouched."""
    lines = text.splitlines(keepends=True)
    out, stage, i = [], None, 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"^  (\w+):\s*$", line)
        if m:
            stage = m.group(1)
        if stage in stages() and line.rstrip() == "    deps:":
            out.append(line)
            i += 1
            keep = []
            while i < len(lines) and lines[i].startswith("      - "):
                entry = lines[i].strip()[2:]
                if not (entry == SRC or entry.startswith(SRC + "/")):
                    keep.append(lines[i])
                i += 1
            out += [f"      - {f}\n" for f in stage_deps(stage)] + keep
            continue
        out.append(line)
        i += 1
    return "".join(out)


if __name__ == "__main__":
    from zubov_exp.config import register

    register()
    DVC_YAML.write_text(rewrite_code_deps(DVC_YAML.read_text()))
    print(f"rewrote the code deps of {len(stages())} stages in {DVC_YAML}")
