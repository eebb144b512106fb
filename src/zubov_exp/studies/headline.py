"""The headline numbers of every result, one small JSON per experiment with shared keys, so
that ``dvc metrics show`` is one short table (a row per experiment, a column per number).

``python -m zubov_exp.studies.headline [--figures DIR]`` (stage ``headline``, < 1 s) reads the
stages' metrics in ``paper_figures/metrics/`` and writes ``paper_figures/metrics/headline/
<experiment>.json``; every number is copied from a stage's metrics file (named in
:data:`SOURCES`), none is computed here.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from zubov_exp.paths import REPO_ROOT

#: headline file -> {key: (metrics file under <figures>/metrics, key path in it)}
SOURCES = {
    "vdp": {"stable_fraction": ("vdp/ivalues.json", "stable_fraction"),
            "suggested_M": ("vdp/ivalues.json", "suggested_M"),
            "misclassified": ("vdp/levelcurves.json", "n_misclassified")},
    "ne39_ivalues": {"stable_fraction": ("ne39/ivalues.json", "stable_fraction"),
                     "suggested_M": ("ne39/ivalues.json", "suggested_M")},
    **{name: {"rmse": (f"{name}/evaluate.json", "val_rmse"),
              "max_abs": (f"{name}/evaluate.json", "val_max_abs"),
              "false_stable": (f"{name}/evaluate.json", "val_verdict_false_stable_rate")}
       for name in ("vdp_nn", "ne39_recipe", "ne39")},
    "ablation_data": {"slope": ("ablations.json", "data.fit.slope"),
                      "slope_ci_low": ("ablations.json", "data.fit.slope_ci95.0"),
                      "slope_ci_high": ("ablations.json", "data.fit.slope_ci95.1")},
}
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
        out[name] = row
    return out


def main(argv: list[str] | None = None) -> dict:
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
