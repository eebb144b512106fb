"""MLflow logging for the app: one local store per output root (no server needed).

Store: SQLite ``<paths.outputs>/mlflow.db`` with the artifacts beside it in
``<paths.outputs>/mlartifacts/<experiment>/`` (``outputs/`` for the full runs,
``outputs/small/`` for the small profile); ``tracking.uri`` points elsewhere. To look:

    .venv/bin/mlflow ui --backend-store-uri sqlite:///outputs/mlflow.db --host 127.0.0.1 --port 5000

Runs are named by their experiment and the values set on the command line
(``ablation_size depth=4 width=80``); a Hydra sweep (``-m``) is one parent run with a child run
per member. Metrics carry the names the stages write (``evaluate.val_rmse``). A run that raises
ends FAILED, one interrupted (Ctrl-C, SIGTERM) KILLED. ``python -m zubov_exp.tracking_import``
loads the committed results of ``paper_figures/metrics/`` into a store.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys
import time
from pathlib import Path
from typing import Iterator, Sequence
from urllib.parse import urlparse

from omegaconf import DictConfig, OmegaConf

log = logging.getLogger(__name__)

#: keys never shown in a run name (they locate the run, they do not define it)
HIDDEN = ("+experiment", "experiment", "+profile", "profile", "paths.", "tracking.", "hydra.",
          "progress")
#: tag that ties the members of one sweep to their parent
SWEEP_TAG = "zubov.sweep_id"
#: identifies this process's sweep: the basic launcher runs every member in this process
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


def run_name(experiment: str, overrides: Sequence[str] = (), only: Sequence[str] | None = None) -> str:
    """``experiment key=value ...`` with each key cut to its last part where that is unique
    (``network.depth=4`` -> ``depth=4``); ``only`` keeps just those keys (a sweep's)."""
    pairs = [(k, v) for k, v in _shown(overrides) if only is None or k in only]
    last = [k.rpartition(".")[2] for k, _ in pairs]
    words = [f"{s if last.count(s) == 1 else k}={v}" for (k, v), s in zip(pairs, last)]
    return " ".join([experiment, *words])[:250]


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
    """``{"num", "keys", "id"}`` when this is a member of a Hydra multirun, else None."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    if not HydraConfig.initialized():
        return None
    hc = HydraConfig.get()
    if hc.mode != RunMode.MULTIRUN:
        return None
    return {"num": int(hc.job.num), "keys": sweep_keys(sys.argv[1:]), "id": _PROCESS_SWEEP}


class Tracker:
    """Thin wrapper so that the app logs the same way with tracking on or off."""

    def __init__(self, run=None, mlflow=None):
        self.run = run
        self._mlflow = mlflow

    @property
    def active(self) -> bool:
        return self.run is not None

    def metrics(self, values: dict) -> None:
        if self.active:
            clean = {k: float(v) for k, v in values.items()
                     if isinstance(v, (int, float)) and not isinstance(v, bool)}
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
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt inside the block, so that the run ends KILLED."""
    def handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def tracking_run(cfg: DictConfig, overrides: list[str] | None = None) -> Iterator[Tracker]:
    """Open an MLflow run for ``cfg`` (or a no-op tracker when ``tracking.enabled`` is false).

    Logs the flattened config as params (values cut to MLflow's length limit), the overrides
    as a tag and the resolved YAML as an artifact. Ends FINISHED, FAILED (an exception) or
    KILLED (KeyboardInterrupt, SIGTERM); a sweep's parent ends with the status of its last member.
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
    exp_name = tc.experiment or cfg.name
    exp_id = experiment_id(client, exp_name, uri)
    job = _hydra_job()
    tags = {"zubov.overrides": " ".join(overrides)[:5000], "zubov.role": "run"}
    parent = None
    if job is not None:
        keys = job["keys"]
        name = tc.run_name or run_name(exp_name, overrides, only=keys or None)
        common = [o for o in overrides if o.partition("=")[0].lstrip("~+") not in keys]
        parent = sweep_parent(client, exp_id, job["id"], run_name(exp_name, common) + " (sweep)",
                              {"zubov.sweep_keys": ",".join(keys)})
        tags.update({SWEEP_TAG: job["id"], "zubov.job_num": str(job["num"]), "zubov.role": "child"})
    else:
        name = tc.run_name or run_name(exp_name, overrides)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    run = mlflow.start_run(experiment_id=exp_id, run_name=name, parent_run_id=parent, tags=tags)
    status = "FAILED"
    try:
        with _sigterm_as_interrupt():
            mlflow.log_params({k: str(v)[:6000] for k, v in flatten(resolved).items()})
            mlflow.log_text(OmegaConf.to_yaml(cfg, resolve=True), "config.yaml")
            log.info("MLflow run %r (%s) in experiment %r at %s", name, run.info.run_id, exp_name, uri)
            yield Tracker(run, mlflow)
        status = "FINISHED"
    except KeyboardInterrupt:
        status = "KILLED"
        raise
    finally:
        mlflow.end_run(status)
        if parent is not None:
            client.set_terminated(parent, status)
