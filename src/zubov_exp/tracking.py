"""MLflow logging for the app: one local store per output root (no server needed).

Store: SQLite ``<paths.outputs>/mlflow.db`` with the artifacts beside it in
``<paths.outputs>/mlartifacts/<experiment>/`` (``outputs/`` for the full runs,
``outputs/small/`` for the small profile); ``tracking.uri`` points elsewhere. To look:

    .venv/bin/mlflow ui --backend-store-uri sqlite:///outputs/mlflow.db --host 127.0.0.1 --port 5000

Runs are named by their experiment and the values set on the command line
(``ablation_size depth=4 width=80``); a Hydra sweep (``-m``) is one parent run with a child run
per member. Metrics carry the names the stages write (``evaluate.val_rmse``); with
``objective: stage.metric`` set, that metric is also logged as ``objective`` (what an Optuna
sweep minimises, the one column to compare trials by). A run that raises ends FAILED, one
interrupted (Ctrl-C, SIGTERM) KILLED. ``python -m zubov_exp.tracking_import`` loads the
committed results of ``paper_figures/metrics/`` into a store.

Sweeps across processes: :class:`zubov_exp.sweeps.SweepCallback` (``hydra.callbacks.sweep`` in
``conf/config.yaml``) creates the parent run once, in the process that launches the sweep,
before any member starts, and hands its id to the members through the sweep's own config
(``hydra.job.env_set.ZUBOV_SWEEP_PARENT``, which Hydra sets in each member's environment,
whatever the launcher: basic, joblib, submitit, SLURM); at the end of the sweep it ends the
parent FINISHED, FAILED or KILLED from its members' endings (and from the sweep's own: a
launching process that raises or is interrupted ends it FAILED / KILLED, see
:func:`zubov_exp.sweeps.end_open_sweeps`). Its ``prepare`` option runs stages (``[generate]``) once for the
sweep's base config before the members, so that members that share a data set do not make it
side by side.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import time
from pathlib import Path
from typing import Iterator, Sequence
from urllib.parse import urlparse

from omegaconf import DictConfig, OmegaConf

from zubov_exp.interrupts import sigterm_as_interrupt

log = logging.getLogger(__name__)

#: keys never shown in a run name (they locate the run, they do not define it)
HIDDEN = ("+experiment", "experiment", "+profile", "profile", "+sweep", "sweep", "paths.",
          "tracking.", "hydra.", "hydra/", "progress", "objective")
#: tag that ties the members of one sweep to their parent
SWEEP_TAG = "zubov.sweep_id"
#: the environment variable that names a member's parent run (set by :class:`zubov_exp.sweeps.SweepCallback`)
PARENT_ENV = "ZUBOV_SWEEP_PARENT"
#: the metric that repeats ``cfg.objective``'s value
OBJECTIVE = "objective"
#: fallback sweep id when no :class:`zubov_exp.sweeps.SweepCallback` runs: right for the basic launcher only,
#: which runs every member in this process
_PROCESS_SWEEP = f"{os.getpid()}-{int(time.time())}"


def default_uri(outputs: str | Path) -> str:
    """The SQLite store of an output root: ``sqlite:///<outputs>/mlflow.db``."""
    return f"sqlite:///{Path(outputs).resolve() / 'mlflow.db'}"


def store_uri(cfg: DictConfig) -> str:
    return cfg.tracking.uri or default_uri(cfg.paths.outputs)


def make_store_folder(uri: str) -> None:
    if uri.startswith("sqlite:///"):
        Path(uri[len("sqlite:///"):]).parent.mkdir(parents=True, exist_ok=True)


def artifact_root(uri: str) -> Path | None:
    """``mlartifacts/`` beside a local store (SQLite file or folder); None for a server."""
    parsed = urlparse(uri)
    if parsed.scheme == "sqlite":
        return Path(uri[len("sqlite:///"):]).resolve().parent / "mlartifacts"
    if parsed.scheme in ("", "file"):
        return Path(parsed.path).resolve() / "mlartifacts"
    return None


def flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _shown(overrides: Sequence[str]) -> list[tuple[str, str]]:
    pairs = []
    for o in overrides:
        key, _, val = o.partition("=")
        if not key.lstrip("~+").startswith(HIDDEN) and not key.startswith(HIDDEN):
            pairs.append((key.lstrip("~+"), val))
    return pairs


def _short(value: str) -> str:
    """A float with many digits (an Optuna trial's ``0.0025850190407269496``) to 4 significant
    ones in a run name; its param keeps every digit."""
    try:
        x = float(value)
    except ValueError:
        return value
    digits = len(value.lstrip("+-").replace(".", "").lstrip("0").partition("e")[0])
    return f"{x:.4g}" if digits > 6 and "." in value else value


def run_name(experiment: str, overrides: Sequence[str] = (), only: Sequence[str] | None = None) -> str:
    """``experiment key=value ...`` with each key cut to its last part where that is unique
    (``network.depth=4`` -> ``depth=4``); ``only`` keeps just those keys (a sweep's)."""
    pairs = [(k, _short(v)) for k, v in _shown(overrides) if only is None or k in only]
    last = [k.rpartition(".")[2] for k, _ in pairs]
    words = [f"{s if last.count(s) == 1 else k}={v}" for (k, v), s in zip(pairs, last)]
    return " ".join([experiment, *words])[:250]


def experiment_name(cfg: DictConfig) -> str:
    """The MLflow experiment of a run of ``cfg``, which also starts its run names.

    ``tracking.experiment`` where the config sets one (a sweep's members share it), else the
    experiment config that ran (Hydra's ``experiment`` choice, ``+experiment=ne39_ivalues``:
    from ``cfg``'s own ``hydra`` node, or the running Hydra job's), and only without one
    ``cfg.name``. Not ``cfg.name`` first: it names the data and figure folders, which an
    experiment may share with another (``ne39_ivalues`` has ``name: ne39``), and its runs would
    then be filed under the other experiment's name.
    """
    if cfg.tracking.experiment:
        return str(cfg.tracking.experiment)
    choices = OmegaConf.select(cfg, "hydra.runtime.choices", default=None)
    if choices is None:
        from hydra.core.hydra_config import HydraConfig

        if HydraConfig.initialized():
            choices = HydraConfig.get().runtime.choices
    chosen = (choices or {}).get("experiment")
    return str(chosen) if chosen else str(cfg.name)


def sweep_keys(argv: Sequence[str]) -> list[str]:
    """Keys that a command line sweeps (``a=1,2``, ``a=range(3)``, ``a=choice(x,y)``)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    args = [a for a in argv if "=" in a and not a.startswith("-")]
    try:
        parsed = OverridesParser.create().parse_overrides(args)
    except Exception:  # not Hydra's syntax: no keys to show
        return []
    return [o.key_or_group for o in parsed if o.is_sweep_override()]


def _hydra_job() -> dict | None:
    """``{"num", "keys", "id", "parent"}`` when this is a member of a Hydra multirun, else None.

    ``parent``: the parent run's id that :class:`zubov_exp.sweeps.SweepCallback` handed down (``None`` without
    the callback: the members then find or make their parent by ``id``, this process's sweep)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    if not HydraConfig.initialized():
        return None
    hc = HydraConfig.get()
    if hc.mode != RunMode.MULTIRUN:
        return None
    parent = os.environ.get(PARENT_ENV) or None
    return {"num": int(hc.job.num), "keys": None if parent else sweep_keys(sys.argv[1:]),
            "id": None if parent else _PROCESS_SWEEP, "parent": parent}


def _torch_threads() -> int | None:
    torch = sys.modules.get("torch")
    return torch.get_num_threads() if torch is not None else None


class Tracker:
    """Thin wrapper so that the app logs the same way with tracking on or off.

    ``objective``: a ``stage.metric`` name; when the stages log it, its value is logged again
    as the metric ``objective``."""

    def __init__(self, run=None, mlflow=None, objective: str | None = None):
        self.run = run
        self._mlflow = mlflow
        self.objective = objective

    @property
    def active(self) -> bool:
        return self.run is not None

    def metrics(self, values: dict) -> None:
        if self.active:
            clean = {k: float(v) for k, v in values.items()
                     if isinstance(v, (int, float)) and not isinstance(v, bool)}
            if self.objective in clean:
                clean[OBJECTIVE] = clean[self.objective]
            self._mlflow.log_metrics(clean)

    def artifact(self, path: str | Path, folder: str | None = None) -> None:
        if self.active and Path(path).exists():
            self._mlflow.log_artifact(str(path), artifact_path=folder)


def experiment_id(client, name: str, uri: str) -> str:
    """The experiment ``name`` of the store, created with its artifacts beside the store."""
    exp = client.get_experiment_by_name(name)
    if exp is not None:
        return exp.experiment_id
    root = artifact_root(uri)
    # the experiment kind makes MLflow 3's UI open the runs table, not its GenAI pages
    return client.create_experiment(name, artifact_location=None if root is None else (root / name).as_uri(),
                                    tags={"mlflow.experimentKind": "custom_model_development"})


def sweep_parent(client, exp_id: str, sweep_id: str, name: str, tags: dict | None = None) -> str:
    """The parent run of sweep ``sweep_id`` (found by its tag, else created)."""
    found = client.search_runs([exp_id], f"tags.`{SWEEP_TAG}` = '{sweep_id}' and tags.`zubov.role` = 'parent'",
                               max_results=1)
    if found:
        return found[0].info.run_id
    run = client.create_run(exp_id, run_name=name, tags={SWEEP_TAG: sweep_id, "zubov.role": "parent",
                                                         **(tags or {})})
    return run.info.run_id


@contextlib.contextmanager
def tracking_run(cfg: DictConfig, overrides: list[str] | None = None) -> Iterator[Tracker]:
    """Open an MLflow run for ``cfg`` (or a no-op tracker when ``tracking.enabled`` is false).

    Logs the flattened config as params (values cut to MLflow's length limit), the overrides
    as a tag and the resolved YAML as an artifact. Ends FINISHED, FAILED (an exception) or
    KILLED (KeyboardInterrupt, SIGTERM). A sweep member is a child of the parent run that
    :class:`zubov_exp.sweeps.SweepCallback` made; without the callback, of a parent found or made by this
    process's sweep id, which then ends with the status of its last member.
    """
    tc = cfg.tracking
    if not tc.enabled:
        yield Tracker()
        return
    import mlflow
    from mlflow.tracking import MlflowClient

    overrides = list(overrides or [])
    uri = store_uri(cfg)
    make_store_folder(uri)
    mlflow.set_tracking_uri(uri)
    client = MlflowClient(uri)
    exp_name = experiment_name(cfg)
    exp_id = experiment_id(client, exp_name, uri)
    job = _hydra_job()
    tags = {"zubov.overrides": " ".join(overrides)[:5000], "zubov.role": "run", "zubov.pid": str(os.getpid())}
    threads = _torch_threads()
    if threads is not None:
        tags["zubov.torch_threads"] = str(threads)
    parent = own_parent = None
    if job is not None and job["parent"] is not None:
        try:  # made by SweepCallback in the launching process, in this store
            ptags = client.get_run(job["parent"]).data.tags
        except Exception:  # another store (a sweep over tracking.uri): a parent of its own
            log.warning("MLflow: sweep parent %s is not in %s", job["parent"], uri)
            job = {**job, "parent": None, "keys": sweep_keys(sys.argv[1:]), "id": _PROCESS_SWEEP}
    if job is not None:
        if job["parent"] is not None:
            parent = job["parent"]
            keys = [k for k in ptags.get("zubov.sweep_keys", "").split(",") if k]
            sweep_id = ptags.get(SWEEP_TAG, parent)
        else:
            keys, sweep_id = job["keys"], job["id"]
            common = [o for o in overrides if o.partition("=")[0].lstrip("~+") not in keys]
            parent = own_parent = sweep_parent(client, exp_id, sweep_id, run_name(exp_name, common) + " (sweep)",
                                               {"zubov.sweep_keys": ",".join(keys)})
        name = tc.run_name or run_name(exp_name, overrides, only=keys or None)
        tags.update({SWEEP_TAG: sweep_id, "zubov.job_num": str(job["num"]), "zubov.role": "child"})
    else:
        name = tc.run_name or run_name(exp_name, overrides)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    run = mlflow.start_run(experiment_id=exp_id, run_name=name, parent_run_id=parent, tags=tags)
    status = "FAILED"
    try:
        with sigterm_as_interrupt():
            mlflow.log_params({k: str(v)[:6000] for k, v in flatten(resolved).items()})
            mlflow.log_text(OmegaConf.to_yaml(cfg, resolve=True), "config.yaml")
            log.info("MLflow run %r (%s) in experiment %r at %s", name, run.info.run_id, exp_name, uri)
            yield Tracker(run, mlflow, cfg.get("objective"))
        status = "FINISHED"
    except KeyboardInterrupt:
        status = "KILLED"
        raise
    finally:
        mlflow.end_run(status)
        if own_parent is not None:
            client.set_terminated(own_parent, status)


def parse_objective(objective: str | None, stages: Sequence[str]) -> tuple[str, str] | None:
    """``"evaluate.val_rmse"`` -> ``("evaluate", "val_rmse")``; a ConfigError when it is not
    ``STAGE.METRIC`` or names a stage that is not in ``stages``; None for None."""
    from zubov_exp.errors import ConfigError

    if objective is None:
        return None
    stage, dot, metric = str(objective).partition(".")
    if not dot or not stage or not metric:
        raise ConfigError(f"objective must be STAGE.METRIC (e.g. evaluate.val_rmse), got {objective!r}")
    if stage not in stages:
        raise ConfigError(f"objective {objective!r}: stage {stage!r} is not run; stages are [{', '.join(stages)}]")
    return stage, metric


def app_config(config: DictConfig) -> DictConfig:
    """The app's part of a Hydra config (without the ``hydra`` node), typed as composed."""
    import copy

    from omegaconf import flag_override

    cfg = copy.deepcopy(config)
    with flag_override(cfg, ["struct", "readonly"], [False, False]):
        cfg.pop("hydra", None)
    return cfg
