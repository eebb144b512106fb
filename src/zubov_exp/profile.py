"""What the ``small`` profile means for every entry point, in one place.

The small profile runs every stage of ``dvc.yaml`` at toy sizes (``make run``,
``experiments/small/run.py``), to show that the whole pipeline runs; its numbers are not
results. One switch turns it on: the environment variable :data:`ENV`
(``ZUBOV_EXP_PROFILE=small``, which run.py sets), or ``+profile=small`` on the Hydra command
line. Each entry point honours it by itself, so that run.py runs dvc.yaml's commands as they
are written:

- the Hydra app (``python -m zubov_exp``) adds ``+profile=small`` to its command line
  (:func:`hydra_overrides`): ``conf/profile/small.yaml`` sets the sizes and moves every output
  to ``outputs/small/``; the app never publishes under a profile (``Context.publish``).
  Sweeps written in an experiment's ``hydra.sweeper.params`` keep their first, middle and last
  values (first and last in a grid of several keys), the data-size sweep scaled down
  :data:`SCALE` (:class:`ThinSweeps`, a Hydra callback the profile config adds). A sweep given
  on the command line is run as given: Hydra's command line beats ``hydra.sweeper.params``.
- the certificates (``python -m zubov_exp.certify``): at most :data:`CERTIFY_N` fresh samples,
  formal boxes no smaller than :data:`CERTIFY_MIN_WIDTH`, no ``--attach`` (it writes beside a
  shipped model);
- the summaries and the scaling study: their default folders are the profile's
  (:func:`figures_root`, :func:`outputs_root`);
- every command: an output path under ``paper_figures/`` or ``models/`` is moved under
  ``outputs/small/`` (:func:`output_path`), so ``paper_figures/``, ``models/`` and
  ``dvc.lock`` stay what ``dvc repro`` made;
- the studies of the shipped NE39 and WECC models (:data:`NO_SMALL_FORM`) have no toy size:
  run.py skips them.

Unlike the Hydra app, where a command-line value beats the profile's, the non-Hydra commands
cap their sizes at the profile's: dvc.yaml's commands spell the full sizes (``--n 20000``).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf, open_dict

from zubov_exp.paths import REPO_ROOT

#: the environment variable that turns a profile on (unset or empty: none)
ENV = "ZUBOV_EXP_PROFILE"
#: the profiles there are (``conf/profile/<name>.yaml``)
PROFILES = ("small",)
#: the small profile's statistical certificate: fresh Algorithm 1 samples at most
CERTIFY_N = 400
#: the small profile's formal certificate: the smallest box side (coarse boxes, a quick proof)
CERTIFY_MIN_WIDTH = 0.02
#: swept keys whose values the small profile scales down, not only thins
SCALE = {"data.n_traj_train": 0.1}
#: the folders of committed results that no command writes into under a profile
PUBLISHED = ("paper_figures", "models")
#: modules (``python -m MODULE``) with no toy size: the studies of the shipped models
NO_SMALL_FORM = ("zubov_exp.studies.threshold", "zubov_exp.studies.label_check",
                 "zubov_exp.studies.short_horizon", "zubov_exp.studies.energy_feature",
                 "zubov_exp.studies.classifier_scaling", "zubov_exp.studies.headline",
                 "zubov_exp.studies.results", "zubov_exp.studies.andes_check")


def active() -> str | None:
    """The profile :data:`ENV` names, or None; for a name not in :data:`PROFILES`, one line
    on stderr and exit code 2."""
    name = os.environ.get(ENV, "").strip()
    if not name:
        return None
    if name not in PROFILES:  # every entry point reads it first: one line, exit code 2
        print(f"zubov_exp: error: {ENV}={name!r}: expected one of [{', '.join(PROFILES)}] "
              f"or unset", file=sys.stderr)
        raise SystemExit(2)
    return name


def is_small() -> bool:
    return active() == "small"


def outputs_root(name: str | None = None) -> Path:
    """``outputs/`` (no profile) or ``outputs/<profile>/``: the app's ``paths.outputs``, for
    profile ``name`` (default: the active one)."""
    name = name or active()
    return REPO_ROOT / "outputs" / name if name else REPO_ROOT / "outputs"


def figures_root(name: str | None = None) -> Path:
    """``paper_figures/`` (no profile) or ``outputs/<profile>/paper_figures/``."""
    name = name or active()
    return outputs_root(name) / "paper_figures" if name else REPO_ROOT / "paper_figures"


def output_path(path: str | os.PathLike) -> Path:
    """Where a command writes ``path``: itself without a profile; under a profile, a path in
    ``paper_figures/`` or ``models/`` moves to the same place under ``outputs/<profile>/``
    (``paper_figures/metrics/vdp/c.json`` -> ``outputs/small/paper_figures/metrics/vdp/c.json``)."""
    path = Path(path)
    name = active()
    if not name:
        return path
    try:
        rel = path.resolve().relative_to(REPO_ROOT.resolve())
    except ValueError:  # outside the repository: not a committed result
        return path
    if rel.parts and rel.parts[0] in PUBLISHED:
        return outputs_root(name) / rel
    return path


def refuse_without_small_form() -> None:
    """Under the small profile, end a command of :data:`NO_SMALL_FORM` (run as
    ``python -m MODULE``) with one line and exit code 2 before it writes anything: it has no
    toy size and would write the committed results (run.py skips these)."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    module = getattr(spec, "name", None)
    if module in NO_SMALL_FORM and active():
        print(f"zubov_exp: error: {module} has no small form; it studies the shipped models and "
              f"writes paper_figures/: run it without {ENV}", file=sys.stderr)
        raise SystemExit(2)


def cap(n: int, small: int) -> int:
    """``n``, at most ``small`` under the small profile."""
    return min(n, small) if is_small() else n


def hydra_overrides(argv: list[str]) -> list[str]:
    """The Hydra app's command line with ``+profile=NAME`` appended when :data:`ENV` names a
    profile and the line chooses none itself. Appended last, the profile comes after
    ``+experiment=...`` in the defaults list, so its sizes win over the experiment's."""
    name = active()
    if not name or any(a.lstrip("+~").startswith("profile=") for a in argv):
        return list(argv)
    return [*argv, f"+profile={name}"]


def thin(values: list[str], keep: int) -> list[str]:
    """First, middle and last (``keep`` = 3) or first and last (``keep`` = 2) of a sweep."""
    if keep not in (2, 3):
        raise ValueError(f"thin: keep must be 2 or 3, got {keep}")
    if len(values) <= keep:
        return list(values)
    idx = [0, len(values) // 2, len(values) - 1] if keep == 3 else [0, len(values) - 1]
    return [values[i] for i in idx]


def thin_params(params: Mapping[str, Any]) -> dict[str, str]:
    """The small profile's form of a basic sweeper's ``params`` (``{key: "v1,v2,..."}``):
    each sweep thinned (:func:`thin`: 3 values of a single swept key, 2 of each key of a grid)
    and the keys of :data:`SCALE` scaled (rounded, at least 1); a fixed value stays."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    parser = OverridesParser.create()
    parsed = {str(k): parser.parse_override(f"{k}={v}") for k, v in params.items()}
    sweeps = [k for k, o in parsed.items() if o.is_sweep_override()]
    keep = 2 if len(sweeps) > 1 else 3
    out = {}
    for key, o in parsed.items():
        if key not in sweeps:
            out[key] = str(params[key])
            continue
        values = thin(list(o.sweep_string_iterator()), keep)
        if key in SCALE:
            values = [str(max(1, round(int(v) * SCALE[key]))) for v in values]
        out[key] = ",".join(values)
    return out


class ThinSweeps(Callback):
    """Hydra callback (``hydra.callbacks.small_profile``, added by ``conf/profile/small.yaml``):
    before the sweeper is made, replace the basic sweeper's ``hydra.sweeper.params`` with
    :func:`thin_params` of it. Other sweepers (Optuna's search space) are left alone."""

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        sweeper = config.hydra.sweeper
        params = sweeper.get("params")
        if not params or not str(sweeper.get("_target_", "")).endswith("BasicSweeper"):
            return
        with open_dict(sweeper):
            sweeper.params = thin_params(OmegaConf.to_container(params, resolve=True))


def skipped(argv: list[str]) -> bool:
    """Whether a command (``python -m MODULE ...``) has no small form (:data:`NO_SMALL_FORM`)."""
    return len(argv) > 2 and argv[1] == "-m" and argv[2] in NO_SMALL_FORM


def clean(argv: list[str] | None = None) -> int:
    """``zubov-exp clean paper_figures/PATTERN ...``: remove the files of ``paper_figures/``
    that match the patterns (a sweep's member figures, which its summary replaces); under a
    profile, those of ``outputs/<profile>/paper_figures/``. A pattern must name a file of
    ``paper_figures/`` (no folder, no ``..``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: zubov-exp clean 'paper_figures/PATTERN' ...  (the files of paper_figures/, "
              "under a profile of outputs/<profile>/paper_figures/, that match)")
        return 0 if argv else 2
    folder = figures_root()
    names = []
    for pattern in argv:  # every pattern checked before anything is removed
        head, _, name = pattern.partition("/")
        if head != "paper_figures" or not name or "/" in name or name.startswith("."):
            print(f"clean: {pattern!r}: expected paper_figures/PATTERN (a file name pattern, "
                  f"e.g. paper_figures/abl_alpha_*.png)", file=sys.stderr)
            return 2
        names.append(name)
    removed = 0
    for name in names:
        for path in sorted(folder.glob(name)) if folder.is_dir() else []:
            if path.is_file():
                path.unlink()
                removed += 1
    print(f"clean: {removed} file(s) removed from {figures_root()}", file=sys.stderr)
    return 0
