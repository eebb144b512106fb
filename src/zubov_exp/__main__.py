"""``python -m zubov_exp +experiment=NAME [overrides]``: the Hydra entry point.

Every user error (a misspelt key, an unknown group option, an override that does not parse,
a value of the wrong type or out of range) ends with one line on stderr,
``zubov_exp: error: ...``, and exit code :data:`USER_ERROR` (2); where the mistake has a
usual fix, the line says what to type (``experiment=vdp``: did you mean ``+experiment=vdp``?;
``sampler.low=3``: a list of as many numbers as the system has states, e.g.
``sampler.low=[-3,-3]``). A command line without ``+experiment=NAME`` runs nothing: it prints
a short usage with the experiments (:func:`usage`) and exits 2. ``ZUBOV_DEBUG=1`` (or
Hydra's own ``HYDRA_FULL_ERROR=1``) shows the full traceback instead. ``--help`` lists the
experiments and the main keys (``conf/hydra/help/zubov.yaml``).

``ZUBOV_EXP_PROFILE=small`` in the environment runs the command line as if it ended with
``+profile=small`` (:func:`zubov_exp.profile.hydra_overrides`): the small profile of
``experiments/small/run.py``, which runs dvc.yaml's commands as they are written.

Ctrl-C or SIGTERM, in any stage (Algorithm 1, training under Lightning, ...), ends the MLflow
run KILLED and the process with one line, ``zubov_exp: interrupted: stage NAME stopped ...``
(:func:`zubov_exp.interrupts.interrupt_message`), and exit code :data:`INTERRUPTED` (130).

The run returns ``objective`` (``stage.metric``, e.g. ``evaluate.val_rmse``) to Hydra: the
value an Optuna sweep (``+sweep=ne39_optuna``) minimises; with ``objective: null``, the last
stage's ``stable_fraction`` as before. A member of a parallel sweep (``hydra/launcher=joblib``
with ``n_jobs`` members at once, ``submitit_*`` with ``cpus_per_task``) runs torch on its
share of the cores, so that the members do not oversubscribe them (:func:`member_threads`).
"""

from __future__ import annotations

import os
import re
import sys
import textwrap

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.errors import HydraException, MissingConfigException, OverrideParseException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException, ValidationError

from zubov_exp.config import STAGES, register
from zubov_exp.interrupts import INTERRUPTED
from zubov_exp.paths import CONF_DIR
from zubov_exp.profile import hydra_overrides

USER_ERROR = 2
PREFIX = "zubov_exp: error: "

register()


def experiments_help(width: int = 100) -> str:
    """``conf/experiment/*.yaml``, one line each: the name and its comment's first sentence."""
    lines = []
    paths = sorted((CONF_DIR / "experiment").glob("*.yaml"), key=lambda p: p.stem.lower())
    col = max([16] + [len(p.stem) + 2 for p in paths])  # the names' column
    for path in paths:
        comment = []
        for ln in path.read_text().splitlines():
            if not ln.startswith("#"):
                break
            if "@package" not in ln:
                comment.append(ln.lstrip("# ").strip())
        text = " ".join(comment)
        end = text.find(". ")
        text = text[: end + 1] if end > 0 else text
        if len(text) > width - col - 2:
            text = text[: width - col - 5].rstrip() + "..."
        lines.append(f"  {path.stem:<{col}}{text}")
    return "\n".join(lines).replace("$", "$$")  # the help template goes through string.Template


OmegaConf.register_new_resolver("zubov_experiments", experiments_help, replace=True)
OmegaConf.register_new_resolver("zubov_stages", lambda: ", ".join(STAGES), replace=True)


#: read once, before :func:`main` sets HYDRA_FULL_ERROR for its own use
DEBUG = os.environ.get("ZUBOV_DEBUG", "") not in ("", "0") or os.environ.get("HYDRA_FULL_ERROR") == "1"


def _first_line(text: str) -> str:
    return next((ln.strip() for ln in str(text).splitlines() if ln.strip()), "")


#: Hydra's words for ``group=option`` where the defaults list has no ``group`` (``experiment=vdp``)
_NOT_IN_DEFAULTS = re.compile(r"Could not override '([^']+)'\. No match in the defaults list\.\s*"
                              r"To append to your default list use (\+\S+)")
#: OmegaConf's words for a scalar given where the schema has a list (``sampler.low=3``)
_NOT_A_LIST = "is not a ListConfig"


def _numbers(values) -> str:
    return "[" + ",".join(f"{float(v):g}" for v in values) + "]"


def list_hint(key: str, value, root: DictConfig | None) -> str:
    """What to type for a list key given a scalar: for ``sampler.low`` / ``sampler.high`` the
    system's dimension and its region's corner as the example (the default those keys
    replace), else the value in brackets."""
    if key in ("sampler.low", "sampler.high") and root is not None:
        try:
            from zubov_exp.systems.registry import build_system

            system = build_system(root.system)
            corner = system.region.low if key.endswith("low") else system.region.high
            example = _numbers(corner) if system.dim <= 6 else f"[{_numbers(corner[:2])[1:-1]},...]"
            return (f"{key} must be a list of {system.dim} numbers for system {system.name}, "
                    f"got {value!r}; e.g. {key}={example} (the region's {key.rpartition('.')[2]} corner)")
        except Exception:  # a system that does not build says so itself later; the plain hint here
            pass
    return f"{key} must be a list, got {value!r}; e.g. {key}=[{value}]"


def describe_error(exc: BaseException) -> str | None:
    """One line for a user error raised while Hydra composes the config; None for a bug."""
    if isinstance(exc, OverrideParseException):
        return f"cannot parse override {exc.override!r}: {_first_line(exc.message)}"
    if isinstance(exc, MissingConfigException):
        group, _, name = (exc.missing_cfg_file or "").rpartition("/")
        if exc.options:
            return (f"unknown {group or 'config'} {name!r}; expected one of "
                    f"[{', '.join(exc.options)}]")
        return _first_line(exc)
    missing_plus = _NOT_IN_DEFAULTS.search(str(exc)) if isinstance(exc, HydraException) else None
    if missing_plus:
        group, suggestion = missing_plus.groups()
        given = suggestion[1:]
        return (f"{given}: no {group} is chosen by default, so there is none to override; "
                f"did you mean {suggestion}?")
    cause = exc.__cause__
    if isinstance(cause, OmegaConfBaseException):
        key = getattr(cause, "full_key", None)
        msg = _first_line(getattr(cause, "msg", None) or cause)
        parent = getattr(cause, "parent_node", None)
        if isinstance(cause, ValidationError) and _NOT_A_LIST in msg and key:
            root = parent._get_root() if isinstance(parent, DictConfig) else None
            return list_hint(key, getattr(cause, "value", None), root)
        if msg.startswith("Key ") and isinstance(parent, DictConfig) and key:
            choices = ", ".join(str(k) for k in parent.keys())
            return f"unknown key {key!r}; expected one of [{choices}]"
        return f"bad value for {key!r}: {msg}" if key else msg
    if isinstance(exc, HydraException):
        lines = [ln.strip() for ln in str(exc).splitlines()
                 if ln.strip() and not ln.startswith("To append")]
        return "; ".join(lines[:2])
    if isinstance(exc, ValueError):  # includes zubov_exp.errors.ConfigError
        return _first_line(exc)
    return None


#: command-line flags that make Hydra print something instead of running the app
_INFO_FLAGS = ("--help", "-h", "--hydra-help", "--cfg", "-c", "--info", "-i", "--version",
               "--shell-completion", "-sc", "--resolve", "--package", "-p")
#: flags that choose another primary config, which may name its experiment itself
_OTHER_CONFIG = ("--config-name", "-cn", "--config-path", "-cp", "--config-dir", "-cd",
                 "--experimental-rerun")


def names_experiment(argv: list[str]) -> bool:
    """Whether a command line runs an experiment: it has ``+experiment=...`` (or
    ``experiment=...``, which Hydra then refuses with a suggestion), only asks Hydra for
    information (``--help``, ``--cfg job``, ...), or picks another primary config."""
    for arg in argv:
        flag = arg.partition("=")[0]
        if arg.lstrip("+~").startswith("experiment=") or flag in _INFO_FLAGS or flag in _OTHER_CONFIG:
            return True
    return False


def usage() -> str:
    """The short usage printed instead of running when no experiment is named."""
    names = sorted((p.stem for p in (CONF_DIR / "experiment").glob("*.yaml")), key=str.lower)
    listed = textwrap.fill(", ".join(names), width=96, initial_indent="  NAME: ",
                           subsequent_indent="        ")
    return (f"usage: python -m zubov_exp +experiment=NAME [key=value ...]\n{listed}\n"
            f"  python -m zubov_exp --help: what each experiment does and the main keys\n"
            f"{PREFIX}no experiment given, nothing run; e.g. python -m zubov_exp +experiment=vdp")


def fail(message: str) -> None:
    print(PREFIX + message, file=sys.stderr)
    sys.exit(USER_ERROR)


def available_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def member_threads(hydra_cfg, cores: int | None = None) -> int | None:
    """Torch threads for one member of a multirun: ``cores // n_jobs`` under the joblib
    launcher (``n_jobs`` < 0 counts as joblib does: -1 = all cores), ``cpus_per_task`` under
    submitit (local or SLURM); None (leave torch alone) for a single run or the basic launcher."""
    from hydra.types import RunMode

    if hydra_cfg.mode != RunMode.MULTIRUN:
        return None
    launcher = hydra_cfg.launcher
    target = str(launcher.get("_target_", ""))
    cores = cores or available_cores()
    if "joblib" in target:
        n_jobs = int(launcher.get("n_jobs") or 1)
        n_jobs = n_jobs if n_jobs > 0 else max(1, cores + 1 + n_jobs)
        return max(1, cores // n_jobs)
    if "submitit" in target:
        return int(launcher.get("cpus_per_task") or 1)
    return None


def objective_of(cfg: DictConfig) -> tuple[str, str] | None:
    """``cfg.objective`` as (stage, metric); a one-line error if it names no stage of the run."""
    from zubov_exp.tracking import parse_objective

    try:
        return parse_objective(cfg.get("objective"), list(cfg.stages))
    except ValueError as exc:
        fail(str(exc))


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def app(cfg: DictConfig) -> float | None:
    from zubov_exp.app.main import run

    hc = HydraConfig.get()
    objective = objective_of(cfg)
    threads = member_threads(hc)
    if threads is not None:
        import torch

        torch.set_num_threads(threads)
    try:
        results = run(cfg, list(hc.overrides.task))
    except ValueError as exc:  # bad config or input: one line, no traceback
        if DEBUG:
            raise
        fail(describe_error(exc))
    if objective is not None:
        stage, metric = objective
        value = (results.get(stage) or {}).get(metric)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            numeric = [k for k, v in (results.get(stage) or {}).items()
                       if isinstance(v, (int, float)) and not isinstance(v, bool)]
            fail(f"objective {cfg.objective!r}: stage {stage!r} wrote no number {metric!r}; "
                 f"it wrote [{', '.join(numeric)}]")
        return float(value)
    last = next(reversed(results.values()), {}) if results else {}
    value = last.get("stable_fraction")
    return float(value) if value is not None else None


def main() -> None:
    """Run the app; Hydra raises its errors to us (HYDRA_FULL_ERROR) and we report them.

    A sweep's parent run that this process opened (:class:`zubov_exp.sweeps.SweepCallback`)
    and that the sweep did not end is ended here: KILLED on Ctrl-C / SIGTERM, FAILED otherwise.
    """
    from zubov_exp.interrupts import interrupt_message, sigterm_as_interrupt
    from zubov_exp.sweeps import SweepAbort, end_open_sweeps

    if not names_experiment(sys.argv[1:]):  # config.yaml alone would run a placeholder "default"
        print(usage(), file=sys.stderr)
        sys.exit(USER_ERROR)
    sys.argv[1:] = hydra_overrides(sys.argv[1:])  # ZUBOV_EXP_PROFILE=small: +profile=small
    os.environ["HYDRA_FULL_ERROR"] = "1"
    try:
        with sigterm_as_interrupt():
            try:
                app()
            except SweepAbort as abort:  # raised by the sweep callback before any member ran
                raise abort.exc from None
    except KeyboardInterrupt as exc:
        end_open_sweeps("KILLED")
        if DEBUG:
            raise
        print(f"zubov_exp: {interrupt_message(exc)}", file=sys.stderr)
        sys.exit(INTERRUPTED)
    except SystemExit as exc:
        if exc.code not in (0, None):
            end_open_sweeps("FAILED")
        raise
    except Exception as exc:
        end_open_sweeps("FAILED")
        message = None if DEBUG else describe_error(exc)
        if message is None:
            raise
        fail(message)
    end_open_sweeps("FAILED")  # ended by on_multirun_end unless the sweep stopped early


if __name__ == "__main__":
    main()
