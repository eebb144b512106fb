"""App stage ``topology``: a grid's one-line diagram from its network data (NE39 or any SwingGrid).

A module of its own so that only the pipeline stages that run it depend on its code
(``tests/test_dvc.py`` derives each DVC stage's deps from the modules of the app stages it runs).
"""

from __future__ import annotations

from zubov_exp.app.context import Context
from zubov_exp.app.registry import stage


@stage("topology")
def run_topology(ctx: Context) -> dict:
    """The grid's one-line diagram (NE39: paper Fig. "New England 10-generator 39-bus System")."""
    if not getattr(ctx.system, "is_grid", False):
        raise ValueError(f"stage 'topology' needs a power-system model; {ctx.system.name!r} has no network")
    network = ctx.system.network
    from zubov_exp.plotting.topology import plot_grid_topology

    fig = plot_grid_topology(ctx.system, ctx.figure(f"{ctx.cfg.name}_topology"))
    ctx.tracker.artifact(fig, "figures")
    metrics = {"n_buses": int(len(network.bus_ids)), "n_branches": int(len(network.branches)),
               "n_generators": int(len(network.gen_buses))}
    ctx.write_metrics("topology", metrics)
    return metrics
