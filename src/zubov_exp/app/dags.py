"""App stage ``dags``: the layered DAGs of f and of the augmented system.

A module of its own so that only the pipeline stages that run it depend on its code
(``tests/test_dvc.py`` derives each DVC stage's deps from the modules of the app stages it runs).
"""

from __future__ import annotations

from zubov_exp.app.context import Context
from zubov_exp.app.registry import stage


@stage("dags")
def run_dags(ctx: Context) -> dict:
    """Paper Figs. "layered DAG" of f and of the augmented system (compositional structure)."""
    if not hasattr(ctx.system, "E"):
        raise ValueError(f"stage 'dags' needs a power-system model; {ctx.system.name!r} has none")
    from zubov_exp.plotting.dag import write_dag_figures

    metrics = write_dag_figures(ctx.figures, m=len(ctx.system.E), system=ctx.system, name=ctx.cfg.name)
    for stem in ("dag_f", "dag_augmented"):
        ctx.tracker.artifact(ctx.figure(f"{ctx.cfg.name}_{stem}"), "figures")
    ctx.write_metrics("dags", metrics)
    return metrics
