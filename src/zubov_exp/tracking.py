"""MLflow logging for the app: one local store for the whole repo (no server needed).

Default store: SQLite at ``<repo>/mlflow.db`` with artifacts in ``<repo>/mlruns`` (MLflow 3
deprecates the plain file store). ``mlflow ui --backend-store-uri sqlite:///mlflow.db``
shows the runs.
"""

from __future__ import annotations

import contextlib
import logging
from pathlib import Path
from typing import Iterator

from omegaconf import DictConfig, OmegaConf

log = logging.getLogger(__name__)


def default_uri(root: str | Path) -> str:
    return f"sqlite:///{Path(root).resolve() / 'mlflow.db'}"


def flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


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


@contextlib.contextmanager
def tracking_run(cfg: DictConfig, overrides: list[str] | None = None) -> Iterator[Tracker]:
    """Open an MLflow run for ``cfg`` (or a no-op tracker when ``tracking.enabled`` is false).

    Logs the flattened config as params (values cut to MLflow's length limit) and the full
    resolved YAML as an artifact.
    """
    tc = cfg.tracking
    if not tc.enabled:
        yield Tracker()
        return
    import mlflow

    uri = tc.uri or default_uri(cfg.paths.root)
    mlflow.set_tracking_uri(uri)
    name = tc.experiment or cfg.name
    exp = mlflow.get_experiment_by_name(name)
    if exp is None:
        artifacts = Path(cfg.paths.root).resolve() / "mlruns"
        exp_id = mlflow.create_experiment(name, artifact_location=artifacts.as_uri())
    else:
        exp_id = exp.experiment_id
    run_name = tc.run_name or (",".join(overrides) if overrides else cfg.name)
    resolved = OmegaConf.to_container(cfg, resolve=True)
    with mlflow.start_run(experiment_id=exp_id, run_name=run_name[:250]) as run:
        params = {k: str(v)[:6000] for k, v in flatten(resolved).items()}
        mlflow.log_params(params)
        mlflow.log_text(OmegaConf.to_yaml(cfg, resolve=True), "config.yaml")
        log.info("MLflow run %s in experiment %r at %s", run.info.run_id, name, uri)
        yield Tracker(run, mlflow)
