"""Stages of the app. Each takes a :class:`Context`, writes its figures and metrics, and
returns its metrics dict; ``@stage`` puts it in the registry (``app/registry.py``). Long
computations go through :func:`~zubov_exp.app.algorithm1.algorithm1` (resumable)."""

from __future__ import annotations

import logging

import numpy as np

from zubov_exp.analysis import inside_curve, polyline_distance, suggest_M
from zubov_exp.app.algorithm1 import algorithm1
from zubov_exp.app.context import Context
from zubov_exp.app.registry import stage
from zubov_exp.plotting.zubov import plot_ivalues, plot_levelcurves, plot_tanh
from zubov_exp.samplers import grid_2d, sample_box
from zubov_exp.solvers import Status
from zubov_exp.solvers.result import status_counts

log = logging.getLogger(__name__)


@stage("ivalues")
def run_ivalues(ctx: Context) -> dict:
    """Sample the region, run Algorithm 1, draw the I-value plot and suggest M from its gap."""
    cfg = ctx.cfg
    x0 = sample_box(ctx.sampling_box(), cfg.sampler.n, kind=cfg.sampler.kind, seed=cfg.sampler.seed)
    out = algorithm1(ctx, x0, "ivalues")
    M = cfg.zubov.M
    sug = suggest_M(out["I"], M)
    stable = out["status"] == Status.CONVERGED
    metrics = {
        "n_samples": int(len(x0)),
        "M": M,
        "alpha": cfg.zubov.alpha_value,
        "delta_I": cfg.zubov.delta_I,
        "stable_fraction": float(stable.mean()),
        "suggested_M": sug["M"],
        "suggested_alpha": sug["alpha"],
        "gap_low": sug["gap_low"],
        "gap_high": sug["gap_high"],
        "n_converged_above_suggested_M": sug["n_above"],
        "max_I_converged": float(out["I"][stable].max()) if stable.any() else float("nan"),
        "seconds_per_point": float(out["wall_time"].mean()),
        "mean_steps": float(out["n_steps"].mean()),
        **status_counts(out["status"]),
    }
    fig = plot_ivalues(out["I"], M, sug, ctx.figure(f"{cfg.name}_ivalues"),
                       title=f"I-value plot, {ctx.system.name} (N = {len(x0)}, M = {M:g})")
    ctx.tracker.artifact(fig, "figures")
    np.savez(ctx.outputs / "ivalues.npz", **out)
    log.info("I-values: stable fraction %.4f, suggested M = %.4g (gap %.4g..%.4g); using M = %g, "
             "alpha = %g; %d diverged, %d capped", metrics["stable_fraction"], sug["M"],
             sug["gap_low"], sug["gap_high"], M, metrics["alpha"], metrics["n_diverged"],
             metrics["n_time_cap"])
    ctx.write_metrics("ivalues", metrics)
    return metrics


@stage("tanh")
def run_tanh(ctx: Context) -> dict:
    fig = plot_tanh(ctx.figure("tanh"))
    ctx.tracker.artifact(fig, "figures")
    metrics = {"one_minus_tanh20": float(2.0 / (np.exp(40.0) + 1.0))}
    ctx.write_metrics("tanh", metrics)
    return metrics


@stage("levelcurves")
def run_levelcurves(ctx: Context) -> dict:
    """V on a fine grid of a 2-D system, its level curves, and the check against the exact
    DOA boundary where the system provides one (``limit_cycle``)."""
    lc = ctx.cfg.levelcurves
    X1, X2, pts = grid_2d(ctx.system.region, lc.n)
    out = algorithm1(ctx, pts, f"grid{lc.n}")
    V = out["V"]
    metrics = {"grid_n": lc.n, "n_points": int(len(pts)), "stable_fraction": float((V < 1).mean()),
               "seconds_per_point": float(out["wall_time"].mean()), **status_counts(out["status"])}
    boundary = None
    if hasattr(ctx.system, "limit_cycle"):
        boundary = ctx.system.limit_cycle()
        dist = polyline_distance(pts, boundary)
        inside = inside_curve(pts, boundary)
        far = dist > lc.boundary_margin
        wrong = far & (inside != (V < 1))
        metrics.update({
            "boundary_margin": lc.boundary_margin,
            "n_checked": int(far.sum()),
            "n_misclassified": int(wrong.sum()),
            "max_V_inside_far": float(V[far & inside].max()) if (far & inside).any() else float("nan"),
        })
        log.info("level curves: %d of %d grid points farther than %g from the limit cycle, "
                 "%d misclassified", metrics["n_checked"], len(pts), lc.boundary_margin,
                 metrics["n_misclassified"])
    fig = plot_levelcurves(X1, X2, V, lc.levels, ctx.figure(f"{ctx.cfg.name}_levelcurves"),
                           boundary=boundary, labels=ctx.system.state_names[:2],
                           title=f"Level curves V(x) = r, {ctx.system.name} ({lc.n}x{lc.n} grid)")
    ctx.tracker.artifact(fig, "figures")
    ctx.write_metrics("levelcurves", metrics)
    return metrics
