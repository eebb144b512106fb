"""Load the committed results (``paper_figures/metrics/<folder>/*.json``) into an MLflow store,
so that they can be browsed and compared in the UI without rerunning anything:

    .venv/bin/python -m zubov_exp.tracking_import      # -> outputs/committed/mlflow.db
    .venv/bin/mlflow ui --backend-store-uri sqlite:///outputs/committed/mlflow.db --host 127.0.0.1

One run per metrics folder. A folder is matched to the experiment (``conf/experiment/*.yaml``)
whose ``name`` pattern produces it (``abl_size_d${network.depth}_w${network.width}`` gives
``abl_size_d2_w80`` -> ``network.depth=2 network.width=80``); where two experiments share a
name (``vdp``, ``vdp_nn``), the one whose stages wrote most of the folder's files. The run's
params are that experiment's composed config with those values, its metrics the numbers of
every JSON file as ``<stage>.<key>`` (as the app logs them). Experiments whose name depends on
swept keys (the ablations, ``ne39_damping``) become one parent run with a child per folder.
Folders no experiment produces go to the MLflow experiment ``other`` without params. Importing
twice adds nothing (runs carry the tag ``zubov.imported_from``).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml
from omegaconf import OmegaConf

from zubov_exp.paths import CONF_DIR, REPO_ROOT
from zubov_exp.tracking import SWEEP_TAG, default_uri, experiment_id, flatten, make_store_folder, run_name

DEFAULT_STORE = REPO_ROOT / "outputs" / "committed"
IMPORTED = "zubov.imported_from"


@dataclass
class Pattern:
    experiment: str  # conf/experiment/<experiment>.yaml
    regex: re.Pattern
    keys: list[str]  # the keys that the name interpolates (a sweep's)


def patterns() -> list[Pattern]:
    out = []
    for path in sorted((CONF_DIR / "experiment").glob("*.yaml")):
        raw = (yaml.safe_load(path.read_text()) or {}).get("name")  # unresolved
        if not isinstance(raw, str):
            continue
        parts = re.split(r"\$\{([^}]+)\}", raw)
        keys = parts[1::2]
        body = "".join(re.escape(p) if i % 2 == 0 else "(.+?)" for i, p in enumerate(parts))
        out.append(Pattern(path.stem, re.compile(f"^{body}$"), keys))
    return out


def _compose(experiment: str, overrides: list[str]):
    from hydra import compose, initialize_config_dir

    from zubov_exp.config import register

    register()
    with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
        return compose("config", overrides=[f"+experiment={experiment}", *overrides])


def match(folder: str, files: list[str], pats: list[Pattern]) -> tuple[Pattern, list[str], object] | None:
    """The experiment behind ``folder``, the overrides its name encodes and its composed config."""
    best = None
    for p in pats:
        m = p.regex.match(folder)
        if not m:
            continue
        overrides = [f"{k}={'null' if v == 'None' else v}" for k, v in zip(p.keys, m.groups())]
        try:
            cfg = _compose(p.experiment, overrides)
        except Exception:  # the name matched but the values do not compose: not this one
            continue
        covered = len(set(files) & set(cfg.stages))
        if best is None or covered > best[0]:
            best = (covered, p, overrides, cfg)
    return None if best is None else best[1:]


def numbers(path: Path) -> dict[str, float]:
    data = json.loads(path.read_text())
    if not isinstance(data, dict):
        return {}
    return {f"{path.stem}.{k}": float(v) for k, v in data.items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and v == v}


def import_metrics(metrics_dir: str | Path, uri: str) -> dict:
    """Import every ``metrics_dir/<folder>/`` into the store ``uri``; returns counts."""
    from mlflow.entities import Metric, Param, RunTag
    from mlflow.tracking import MlflowClient

    make_store_folder(uri)
    client = MlflowClient(uri)
    pats = patterns()
    parents: dict[str, str] = {}
    done = skipped = 0
    for folder in sorted(p for p in Path(metrics_dir).iterdir() if p.is_dir()):
        files = sorted(folder.glob("*.json"))
        if not files:
            continue
        found = match(folder.name, [f.stem for f in files], pats)
        if found is None:
            exp_name, name, params, parent = "other", folder.name, {}, None
        else:
            pat, overrides, cfg = found
            exp_name = cfg.tracking.experiment or cfg.name
            name = run_name(exp_name, overrides)
            params = {k: str(v)[:6000] for k, v in flatten(OmegaConf.to_container(cfg, resolve=True)).items()}
            parent = None
            if pat.keys:  # a sweep: one parent per experiment
                exp_id = experiment_id(client, exp_name, uri)
                if exp_name not in parents:
                    parents[exp_name] = _parent(client, exp_id, exp_name, pat.keys)
                parent = parents[exp_name]
        exp_id = experiment_id(client, exp_name, uri)
        if client.search_runs([exp_id], f"tags.`{IMPORTED}` = '{folder.name}'", max_results=1):
            skipped += 1
            continue
        tags = {IMPORTED: folder.name, "zubov.role": "run" if parent is None else "child"}
        if parent is not None:
            tags.update({"mlflow.parentRunId": parent, SWEEP_TAG: f"import:{exp_name}"})
        run = client.create_run(exp_id, run_name=name, tags=tags)
        metrics = {}
        for f in files:
            metrics.update(numbers(f))
            client.log_artifact(run.info.run_id, str(f), "metrics")
        client.log_batch(run.info.run_id, metrics=[Metric(k, v, 0, 0) for k, v in metrics.items()],
                         params=[Param(k, v) for k, v in params.items()],
                         tags=[RunTag("zubov.source", str(folder))])
        client.set_terminated(run.info.run_id, "FINISHED")
        done += 1
    return {"runs": done, "skipped": skipped, "sweeps": len(parents)}


def _parent(client, exp_id: str, exp_name: str, keys: list[str]) -> str:
    sweep = f"import:{exp_name}"
    found = client.search_runs([exp_id], f"tags.`{SWEEP_TAG}` = '{sweep}' and tags.`zubov.role` = 'parent'",
                               max_results=1)
    if found:
        return found[0].info.run_id
    run = client.create_run(exp_id, run_name=f"{exp_name} (sweep, committed)",
                            tags={SWEEP_TAG: sweep, "zubov.role": "parent", "zubov.sweep_keys": ",".join(keys)})
    client.set_terminated(run.info.run_id, "FINISHED")
    return run.info.run_id


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m zubov_exp.tracking_import", description=__doc__.splitlines()[0])
    ap.add_argument("--metrics", type=Path, default=REPO_ROOT / "paper_figures" / "metrics",
                    help="folder of <run>/<stage>.json (default: paper_figures/metrics)")
    ap.add_argument("--uri", default=None,
                    help=f"MLflow store (default: {default_uri(DEFAULT_STORE)})")
    args = ap.parse_args(argv)
    if not args.metrics.is_dir():
        print(f"python -m zubov_exp.tracking_import: error: no folder {args.metrics}", file=sys.stderr)
        return 2
    uri = args.uri or default_uri(DEFAULT_STORE)
    out = import_metrics(args.metrics, uri)
    print(f"{out['runs']} runs imported ({out['skipped']} already there, {out['sweeps']} sweeps) into {uri}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
