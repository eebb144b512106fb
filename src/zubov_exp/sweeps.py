"""The Hydra callback that makes a sweep one MLflow parent run with its members as children.

It lives above the app (it runs the sweep's ``prepare`` stages through
:func:`zubov_exp.app.main.run`) and uses the store helpers of :mod:`zubov_exp.tracking`, which
the app itself logs through; ``conf/config.yaml`` names it under ``hydra.callbacks.sweep``.
"""

from __future__ import annotations

import logging
import os
import uuid
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf, open_dict

from zubov_exp.tracking import (
    PARENT_ENV, SWEEP_TAG, SweepAbort, _OPEN_SWEEPS, _app_config, _sweep_overrides, check_sweep_keys, end_sweep, experiment_id, experiment_name, launcher_name, make_store_folder, parse_objective, run_name, store_uri, sweeper_name,
)

log = logging.getLogger(__name__)


class SweepCallback(Callback):
    """Hydra callback (``hydra.callbacks.sweep``): one MLflow parent run per multirun.

    ``on_multirun_start`` (launching process, before any member): checks the swept keys, runs
    the ``prepare`` stages once for the sweep's base config (tracking off, figures and metrics
    under ``<paths.outputs>/sweep_prepare/``), creates the parent run and appends
    ``++hydra.job.env_set.ZUBOV_SWEEP_PARENT=<run id>`` to the sweep's Hydra overrides, so that
    every member's config (composed in whatever process runs it) sets it.
    ``on_multirun_end``: ends the parent from its members' statuses.
    """

    def __init__(self, prepare: Sequence[str] | None = None) -> None:
        self.prepare = list(prepare or [])
        self.parent: str | None = None
        self.uri: str | None = None
        self.direction = "minimize"

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        # Hydra turns a callback's exception into a warning and goes on: a bad sweep or a
        # failed preparation must stop it, so they leave as SweepAbort (a BaseException)
        try:
            self._check(config)
            if self.prepare:
                self._prepare(config)
        except Exception as exc:
            raise SweepAbort(exc) from exc
        if config.tracking.enabled:
            try:
                self._open_parent(config)
            except Exception as exc:  # the members then find or make a parent themselves
                log.warning("MLflow: no parent run for this sweep (%s: %s)", type(exc).__name__, exc)

    def _check(self, config: DictConfig) -> None:
        from zubov_exp.errors import ConfigError

        keys, _ = _sweep_overrides(config)
        check_sweep_keys(config, keys)
        if sweeper_name(config) == "optuna":
            direction = OmegaConf.select(config, "hydra.sweeper.direction", default="minimize")
            self.direction = str(getattr(direction, "name", direction)).lower()
            if not config.get("objective"):
                raise ConfigError("an Optuna sweep needs objective=STAGE.METRIC (e.g. objective=evaluate.val_rmse)")
        stages = config.stages if OmegaConf.is_list(config.stages) else []
        parse_objective(config.get("objective"), list(stages))

    def _open_parent(self, config: DictConfig) -> None:
        from mlflow.tracking import MlflowClient

        keys, common = _sweep_overrides(config)
        sweeper = sweeper_name(config)
        uri = store_uri(config)
        make_store_folder(uri)
        client = MlflowClient(uri)
        exp_name = experiment_name(config)  # the members' experiment
        exp_id = experiment_id(client, exp_name, uri)
        sweep_id = f"{uuid.uuid4().hex[:12]}-{os.getpid()}"
        label = "optuna" if sweeper == "optuna" else "sweep"
        run = client.create_run(exp_id, run_name=run_name(exp_name, common) + f" ({label})", tags={
            SWEEP_TAG: sweep_id, "zubov.role": "parent", "zubov.sweep_keys": ",".join(keys),
            "zubov.sweeper": sweeper, "zubov.launcher": launcher_name(config),
            "zubov.overrides": " ".join(config.hydra.overrides.task)[:5000],
            **({"zubov.objective": str(config.objective)} if config.get("objective") else {})})
        self.parent, self.uri = run.info.run_id, uri
        _OPEN_SWEEPS[self.parent] = uri
        with open_dict(config.hydra):  # the members' configs are composed with these overrides
            config.hydra.overrides.hydra.append(f"++hydra.job.env_set.{PARENT_ENV}='{self.parent}'")
        log.info("MLflow sweep %r (%s): parent run %s in %s", exp_name, sweep_id, self.parent, uri)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        if self.parent is not None and self.parent in _OPEN_SWEEPS:
            end_sweep(self.parent, self.uri, None, self.direction)

    def _prepare(self, config: DictConfig) -> None:
        from zubov_exp.app.main import run

        cfg = _app_config(config)
        outputs = Path(str(OmegaConf.select(config, "paths.outputs")))
        with open_dict(cfg):
            cfg.stages = self.prepare
            cfg.tracking.enabled = False
            cfg.objective = None
            cfg.paths.figures = str(outputs / "sweep_prepare")
            try:
                str(cfg.name)
            except Exception:  # a name that only a member can resolve (${hydra:job.num})
                cfg.name = "sweep_prepare"
        log.info("sweep: preparing %s once for the base config", self.prepare)
        run(cfg, [])
