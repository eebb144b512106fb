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
from typing import Any, Sequence

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf, open_dict

from zubov_exp.tracking import (
    OBJECTIVE,
    PARENT_ENV,
    SWEEP_TAG,
    app_config,
    experiment_id,
    experiment_name,
    make_store_folder,
    parse_objective,
    run_name,
    store_uri,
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

        cfg = app_config(config)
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


# --- sweeps across processes: one parent run per sweep, made by the launching process ------------

#: parent runs this process opened and has not ended: {run_id: store uri}
_OPEN_SWEEPS: dict[str, str] = {}


def _sweep_overrides(config: DictConfig) -> tuple[list[str], list[str]]:
    """(swept keys, the other task overrides) of a multirun's config: the command line's sweep
    overrides (``a=1,2``) and the keys of ``hydra.sweeper.params`` (Optuna's search space, or
    the basic sweeper's ``params``)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    task = list(config.hydra.overrides.task)
    parsed = OverridesParser.create().parse_overrides(task)
    keys = [o.key_or_group for o in parsed if o.is_sweep_override()]
    params = OmegaConf.select(config, "hydra.sweeper.params", default=None)
    for key in (params or {}):
        if key not in keys:
            keys.append(str(key))
    common = [o.input_line for o in parsed if not o.is_sweep_override() and o.key_or_group not in keys]
    return keys, common


_NOT_FOUND = object()


def check_sweep_keys(config: DictConfig, keys: Sequence[str]) -> None:
    """Every swept key names a config value or a config group (``+key`` adds one): else a
    :class:`zubov_exp.errors.ConfigError` naming it, before any member runs."""
    from zubov_exp.errors import ConfigError

    choices = OmegaConf.select(config, "hydra.runtime.choices", default=None) or {}
    for key in keys:
        if key.startswith(("+", "~", "hydra.", "hydra/")) or key in choices:
            continue
        if OmegaConf.select(config, key, default=_NOT_FOUND, throw_on_missing=False) is _NOT_FOUND:
            where = "hydra.sweeper.params" if key in (OmegaConf.select(config, "hydra.sweeper.params",
                                                                        default=None) or {}) else "the sweep"
            parent, _, leaf = key.rpartition(".")
            node = OmegaConf.select(config, parent, default=None) if parent else config
            known = (f"; {parent or 'the config'} has [{', '.join(map(str, node.keys()))}]"
                     if isinstance(node, DictConfig) else "")
            raise ConfigError(f"unknown parameter {key!r} in {where}{known}")


def sweeper_name(config: DictConfig) -> str:
    target = str(OmegaConf.select(config, "hydra.sweeper._target_", default="") or "")
    return "optuna" if "optuna" in target.lower() else "basic"


def launcher_name(config: DictConfig) -> str:
    return str(OmegaConf.select(config, "hydra.runtime.choices", default={}).get("hydra/launcher", "basic"))


_SEVERITY = ["FINISHED", "KILLED", "FAILED"]


def status_of_members(statuses: Sequence[str]) -> str:
    """A sweep's status from its members': FAILED if one failed, else KILLED if one was killed
    or is still running, else FINISHED."""
    if "FAILED" in statuses:
        return "FAILED"
    if "KILLED" in statuses or "RUNNING" in statuses or "SCHEDULED" in statuses:
        return "KILLED"
    return "FINISHED"


def end_sweep(parent: str, uri: str, status: str | None = None, direction: str = "minimize") -> str:
    """End the parent run ``parent``: with ``status``, or with the status its children give;
    logs ``best_objective`` (and tags ``zubov.best_run``) when children logged ``objective``."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    run = client.get_run(parent)
    children = client.search_runs([run.info.experiment_id], f"tags.`mlflow.parentRunId` = '{parent}'",
                                  max_results=10_000)
    members = status_of_members([c.info.status for c in children])
    status = members if status is None else max(status, members, key=_SEVERITY.index)
    scored = [(c.data.metrics[OBJECTIVE], c.info.run_id) for c in children if OBJECTIVE in c.data.metrics]
    if scored:
        best = (min if direction == "minimize" else max)(scored)
        client.log_metric(parent, "best_objective", best[0])
        client.set_tag(parent, "zubov.best_run", best[1])
    client.set_tag(parent, "zubov.n_members", str(len(children)))
    client.set_terminated(parent, status)
    _OPEN_SWEEPS.pop(parent, None)
    log.info("MLflow sweep %s ended %s (%d members)", parent, status, len(children))
    return status


def end_open_sweeps(status: str) -> None:
    """End every parent run this process opened and did not end (the launching process raised,
    was interrupted or exits): FAILED / KILLED as given, or worse if a member says so."""
    for parent, uri in list(_OPEN_SWEEPS.items()):
        try:
            end_sweep(parent, uri, status)
        except Exception as exc:  # never hide the error that brought us here
            log.warning("could not end MLflow sweep %s: %s", parent, exc)
            _OPEN_SWEEPS.pop(parent, None)


class SweepAbort(BaseException):
    """A sweep that must not start (bad keys, a failed ``prepare``): raised past Hydra's
    callback wrapper, which would turn an Exception into a warning; ``exc`` is the cause."""

    def __init__(self, exc: BaseException) -> None:
        super().__init__(str(exc))
        self.exc = exc
