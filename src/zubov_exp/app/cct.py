"""App stage ``cct``: critical clearing times of a grid's fault cases, three methods.

The study itself is :mod:`zubov_exp.transient.study` (also a command line of its own); this
stage runs it on the configured system (its ``D``) with the ``cct`` settings, writes the
case table ``metrics/<name>/cct_cases.json`` (resumable: a rerun with the same settings
computes only the cases it lacks), the summary ``metrics/<name>/cct.json`` (MLflow metrics)
and the figures ``<name>_V.png`` and ``<name>_bars.png`` (``ne39_cct_V.png``, ...). A
module of its own so that only the pipeline stages that run it depend on the transient code.
"""

from __future__ import annotations

import logging

from zubov_exp.app.context import Context
from zubov_exp.app.registry import stage

log = logging.getLogger(__name__)


@stage("cct")
def run_cct(ctx: Context) -> dict:
    from zubov_exp.models import load_model
    from zubov_exp.paths import REPO_ROOT
    from zubov_exp.transient.study import run_study, study_settings

    if not getattr(ctx.system, "is_grid", False):
        raise ValueError(f"stage 'cct' needs a power grid (ne39 or another SwingGrid), got "
                         f"{ctx.system.name!r}")
    c = ctx.cfg.cct
    model = load_model(c.model) if c.model else None
    settings = study_settings(c.tol, c.t_range, ctx.system.D, c.model)
    cases = ctx.figures / "metrics" / ctx.cfg.name / "cct_cases.json"
    table = run_study(ctx.system, model, settings, cases, ctx.figures, n_cases=c.cases,
                      curve_points=c.curve_points, echo=log.info, prefix=ctx.cfg.name,
                      cases=c.fault_cases, figure_cases=c.figure_cases,
                      andes=None if c.andes is None else REPO_ROOT / c.andes)
    for stem in (f"{ctx.cfg.name}_V", f"{ctx.cfg.name}_bars"):
        ctx.tracker.artifact(ctx.figure(stem), "figures")
    ctx.tracker.artifact(cases, "metrics")
    metrics = {k: v for k, v in table["summary"].items() if v is not None}
    ctx.write_metrics("cct", metrics)
    return metrics
