"""What the NE39 studies share: their command-line roots, the ``ne39`` data sets and how a
classifier is scored.

The data sets are those of stage ``ne39``, named in ``<figures>/metrics/ne39/generate.json``
and stored under ``<outputs>/datasets/`` (keyed by their settings, not tracked by git). A
missing one is made again by the app's ``generate`` stage, which writes the same keyed,
resumable shards (so a fresh clone can rerun a study); its own figure and metrics go to
``<outputs>/studies/data/``, never to ``paper_figures/``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from scipy.stats import rankdata

from zubov_exp.paths import REPO_ROOT
from zubov_exp.point_kinds import PointKind

#: the experiment whose data sets and model the studies read (``--experiment`` changes it)
EXPERIMENT = "ne39"
#: the system they study (``conf/system/ne39.yaml``)
SYSTEM = "ne39"
#: settings that shrink only the training split (the other splits' keys do not depend on them)
WITHOUT_TRAINING_SET = ["data.n_traj_train=100", "data.boundary_pairs=0"]


def parser(doc: str) -> argparse.ArgumentParser:
    """An argument parser with the roots every study takes (the small profile moves them)."""
    from zubov_exp.profile import refuse_without_small_form

    refuse_without_small_form()
    ap = argparse.ArgumentParser(description=doc.strip().splitlines()[0])
    ap.add_argument("--figures", type=Path, default=REPO_ROOT / "paper_figures",
                    help="the app's paths.figures: metrics are read from and written to <figures>/metrics")
    ap.add_argument("--outputs", type=Path, default=REPO_ROOT / "outputs",
                    help="the app's paths.outputs: data sets in <outputs>/datasets")
    ap.add_argument("--model", type=Path, default=REPO_ROOT / "models" / EXPERIMENT,
                    help="the composite model folder (default models/ne39)")
    return ap


def experiment_option(ap: argparse.ArgumentParser) -> None:
    """``--experiment NAME`` for a study that can read another experiment's data sets and
    model (``models/NAME`` unless ``--model`` is given): ``args.experiment``, see
    :func:`load_sets` and :func:`model_path`."""
    ap.add_argument("--experiment", default=EXPERIMENT,
                    help=f"the experiment whose data sets and model are studied (default {EXPERIMENT})")
    ap.set_defaults(model=None)


def experiment_of(args) -> str:
    """The experiment a study reads: ``args.experiment`` if it has that option, else ne39."""
    return getattr(args, "experiment", EXPERIMENT)


def model_path(args) -> Path:
    """``--model``, else the experiment's exported model ``models/<experiment>``."""
    return args.model if args.model is not None else REPO_ROOT / "models" / experiment_of(args)


def _regenerate(args, splits) -> None:
    name = experiment_of(args)
    cmd = [sys.executable, "-m", "zubov_exp", f"+experiment={name}", "stages=[generate]",
           f"name={name}_study_data", f"paths.outputs={args.outputs}",
           f"paths.figures={args.outputs / 'studies' / 'data'}", "tracking.enabled=false"]
    if "train" not in splits:
        cmd += WITHOUT_TRAINING_SET
    print("studies: data set missing, regenerating:", " ".join(cmd), file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True, cwd=REPO_ROOT)


def load_sets(args, *splits: str) -> list[dict]:
    """The data sets of stage :func:`experiment_of` ``(args)``, e.g. ``load_sets(args, "train", "val")``."""
    gen_path = args.figures / "metrics" / experiment_of(args) / "generate.json"
    gen = json.loads(gen_path.read_text())
    paths = [args.outputs / "datasets" / gen[f"{s}_file"] for s in splits]
    if not all(p.exists() for p in paths):
        _regenerate(args, splits)
    missing = [str(p) for p in paths if not p.exists()]
    if missing:
        raise FileNotFoundError(f"{missing}: not what the app's generate stage makes now; "
                                f"{gen_path} is out of date (rerun stage {experiment_of(args)})")
    return [dict(np.load(p)) for p in paths]


def write_result(args, name: str, out) -> Path:
    """Print a study's result and write it as ``<figures>/metrics/studies/<name>.json``."""
    text = json.dumps(out, indent=2)
    print(text)
    path = args.figures / "metrics" / "studies" / f"{name}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text + "\n")
    return path


def roc_auc(score_pos: np.ndarray, score_neg: np.ndarray) -> float:
    """P(score of a random positive > score of a random negative) (Mann-Whitney U / n1 n0)."""
    r = rankdata(np.concatenate([score_pos, score_neg]))
    n1, n0 = len(score_pos), len(score_neg)
    return float((r[:n1].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


def scores(p_unstable: np.ndarray, unstable: np.ndarray, fu_target: float) -> dict:
    """Verdict errors of ``p > theta`` = unstable, at 0.5 and at a given false-unstable rate."""
    pu, ps = p_unstable[unstable], p_unstable[~unstable]
    theta_fu = float(np.quantile(ps, 1.0 - fu_target))  # this fraction of stable points above it
    return {"auc": roc_auc(pu, ps),
            "false_stable_at_0.5": float(np.mean(pu <= 0.5)),
            "false_unstable_at_0.5": float(np.mean(ps > 0.5)),
            "false_unstable_target": fu_target,
            "false_stable_at_target": float(np.mean(pu <= theta_fu))}


def operating_point(shipped, val: dict) -> tuple[np.ndarray, np.ndarray, dict]:
    """The validation set's uniform samples, their labels (True = V = 1) and the shipped
    composite model's scores there; every study compares at its false-unstable rate
    (``scores(...)["false_unstable_target"]``)."""
    xs, unstable = uniform_samples(val)
    p = shipped.unstable_score(xs)
    return xs, unstable, scores(p, unstable, float(np.mean(p[~unstable] > shipped.theta)))


def uniform_samples(val: dict) -> tuple[np.ndarray, np.ndarray]:
    """The validation set's uniform samples of R and their labels (True = V = 1)."""
    samples = val["kind"] == PointKind.SAMPLE
    return val["x"][samples], val["V"][samples] >= 1
