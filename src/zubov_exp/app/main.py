"""Wire a composed config into stages: validate, build the system, open MLflow, run stages."""

from __future__ import annotations

import logging

from omegaconf import DictConfig

import zubov_exp.app.cct  # noqa: F401  (the @stage functions of these modules
import zubov_exp.app.dags  # noqa: F401
import zubov_exp.app.fault_on  # noqa: F401
import zubov_exp.app.learning  # noqa: F401  fill the stage registry; one module per
import zubov_exp.app.stages  # noqa: F401  figure family, so that a DVC stage depends only
import zubov_exp.app.topology  # noqa: F401  on the code of the app stages it runs)
from zubov_exp.app.context import Context
from zubov_exp.app.registry import stage_functions
from zubov_exp.config import validate
from zubov_exp.interrupts import StageInterrupted
from zubov_exp.plotting.style import set_marker
from zubov_exp.systems.registry import build_system
from zubov_exp.tracking import tracking_run

log = logging.getLogger(__name__)


def run(cfg: DictConfig, overrides: list[str] | None = None) -> dict:
    """Run every stage in ``cfg.stages``; returns ``{stage: metrics}``.

    Raises :class:`zubov_exp.config.ConfigError` / ``ValueError`` on bad config before any work.
    """
    functions = stage_functions()
    typed = validate(cfg)
    system = build_system(cfg.system)
    results = {}
    set_marker(f"{typed.profile} profile" if typed.profile else None)  # "small profile" in titles
    with tracking_run(cfg, overrides) as tracker:
        ctx = Context(typed, system, tracker)
        ctx.outputs.mkdir(parents=True, exist_ok=True)
        try:
            for stage in typed.stages:
                log.info("stage %s", stage)
                try:
                    results[stage] = functions[stage](ctx)
                except KeyboardInterrupt as exc:  # Ctrl-C / SIGTERM: say which stage stopped
                    raise StageInterrupted(stage, list(results)) from exc
        finally:
            ctx.close()
    return results
