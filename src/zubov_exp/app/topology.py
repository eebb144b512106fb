"""App stage ``topology``: the NE39 one-line diagram from the network data.

A module of its own so that only the pipeline stages that run it depend on its code
(``tests/test_dvc.py`` derives each DVC stage's deps from the modules of the app stages it runs).
"""

from __future__ import annotations

from zubov_exp.app.context import Context
from zubov_exp.app.registry import stage


@stage("topology")
def run_topology(ctx: Context) -> dict:
    """Paper Fig. "New England 10-generator 39-bus System", drawn from the network data."""
    network = getattr(ctx.system, "network", None)
    if network is None:
        raise ValueError(f"stage 'topology' needs a power-system model; {ctx.system.name!r} has no network")
    from zubov_exp.plotting.topology import plot_ne39_topology

    fig = plot_ne39_topology(ctx.system, ctx.figure(f"{ctx.cfg.name}_topology"))
    ctx.tracker.artifact(fig, "figures")
    metrics = {"n_buses": int(len(network.bus_ids)), "n_branches": int(len(network.branches)),
               "n_generators": int(len(network.gen_buses))}
    ctx.write_metrics("topology", metrics)
    return metrics
