"""The headline numbers, one small JSON per result with the same two keys (``value``, ``what``),
so that ``dvc metrics show`` is one narrow table: a row per result, every cell filled.

``python -m zubov_exp.studies.headline [--figures DIR]`` (stage ``headline``, < 1 s) reads the
stages' metrics in ``paper_figures/metrics/`` and writes ``paper_figures/metrics/headline/
<result>.json``; every value is copied from a stage's metrics file (named in :data:`SOURCES`),
none is computed here. One file per result, not per experiment: experiments report different
numbers, and ``dvc metrics show`` gives every key of every file a column, so files per
experiment made a wide table of mostly empty (``-``) cells.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from zubov_exp.paths import REPO_ROOT

#: (result, metrics file under <figures>/metrics, key path in it, what the number is); a result
#: is ``<experiment>_<quantity>``, the name of its headline file
RESULTS = [
    ("vdp_stable_fraction", "vdp/ivalues.json", "stable_fraction", "fraction of samples stable"),
    ("vdp_suggested_M", "vdp/ivalues.json", "suggested_M", "M from the I-value gap"),
    ("vdp_misclassified", "vdp/levelcurves.json", "n_misclassified", "grid points misclassified"),
    ("ne39_ivalues_stable_fraction", "ne39/ivalues.json", "stable_fraction", "fraction of samples stable"),
    ("ne39_ivalues_suggested_M", "ne39/ivalues.json", "suggested_M", "M from the I-value gap"),
    *[row for name in ("vdp_nn", "ne39_recipe", "ne39") for row in (
        (f"{name}_rmse", f"{name}/evaluate.json", "val_rmse", "V_NN validation RMSE"),
        (f"{name}_max_abs", f"{name}/evaluate.json", "val_max_abs", "V_NN validation max |error|"),
        (f"{name}_false_stable", f"{name}/evaluate.json", "val_verdict_false_stable_rate",
         "unstable called stable (val.)"))],
    ("ablation_data_slope", "ablations.json", "data.fit.slope", "log-log slope, RMSE vs data"),
    ("ablation_data_slope_ci_low", "ablations.json", "data.fit.slope_ci95.0", "the slope's 95 % CI, low"),
    ("ablation_data_slope_ci_high", "ablations.json", "data.fit.slope_ci95.1", "the slope's 95 % CI, high"),
]
#: headline file -> {key: (metrics file under <figures>/metrics, key path in it)}
SOURCES = {result: {"value": (rel, path)} for result, rel, path, _ in RESULTS}
#: headline file -> what its value is (its ``what`` key)
WHAT = {result: what for result, _, _, what in RESULTS}
#: the stage metrics folder of each app run (vdp_nn shares ``vdp/``)
FOLDER = {"vdp_nn": "vdp"}


def _get(node, path: str):
    for part in path.split("."):
        node = node[int(part)] if isinstance(node, list) else node[part]
    return node


def source(metrics: Path, rel: str) -> Path:
    """The stage metrics file ``rel`` of :data:`SOURCES` under ``metrics``."""
    folder, _, file = rel.rpartition("/")
    return metrics / FOLDER.get(folder, folder) / file if folder else metrics / file


def headline(metrics: Path) -> dict[str, dict]:
    out = {}
    for name, keys in SOURCES.items():
        row = {}
        for key, (rel, path) in keys.items():
            src = source(metrics, rel)
            if not src.exists():
                raise FileNotFoundError(f"{src}: run the stage that writes it first (headline {name}.{key})")
            row[key] = _get(json.loads(src.read_text()), path)
        out[name] = {**row, "what": WHAT[name]}
    return out


def main(argv: list[str] | None = None) -> dict:
    from zubov_exp.profile import refuse_without_small_form

    refuse_without_small_form()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figures", type=Path, default=REPO_ROOT / "paper_figures",
                    help="the app's paths.figures (metrics in <figures>/metrics)")
    args = ap.parse_args(argv)
    metrics = args.figures / "metrics"
    out = headline(metrics)
    (metrics / "headline").mkdir(parents=True, exist_ok=True)
    for name, row in out.items():
        (metrics / "headline" / f"{name}.json").write_text(json.dumps(row, indent=2) + "\n")
    return out


if __name__ == "__main__":
    main()
