"""Algorithm 2 stages: ``generate`` (data sets), ``train`` (Lightning), ``evaluate``.

Files under ``outputs/``: ``datasets/<system>-<split>-<hash>.npz`` (+ ``.json`` with sizes,
seed, hash; :class:`~zubov_exp.data.datasets.DataSets` names and reads them) and
``<name>/model/`` (the trained model). Figures and metrics go to :attr:`Context.figures`
(``paper_figures/`` in a publishing run, the dvc.yaml stages).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import shutil
import time
from pathlib import Path

import numpy as np

from zubov_exp.app.algorithm1 import algorithm1
from zubov_exp.app.context import Context
from zubov_exp.app.datasets import datasets_of
from zubov_exp.app.registry import stage
from zubov_exp.config import AppConfig
from zubov_exp.data.boundary import add_boundary_points
from zubov_exp.data.datasets import ROW_KEYS, dataset_hash, finished_file, training_arrays
from zubov_exp.data.generate import build_dataset
from zubov_exp.data.shards import save_atomic
from zubov_exp.models.config import NetworkConfig
from zubov_exp.point_kinds import PointKind

log = logging.getLogger(__name__)


@stage("generate")
def run_generate(ctx: Context) -> dict:
    """Training, validation (and test) sets, generated independently with their own seeds."""
    from zubov_exp.plotting.training import plot_V_histogram

    cfg = ctx.cfg
    metrics = {}
    for split in cfg.data.splits():
        data, info, seconds = generate_split(ctx, split)
        metrics.update({f"{split}_{key}": v for key, v in info.items()})
        metrics[f"{split}_seconds"] = seconds
        log.info("%s set: %d points (%d of %d trajectories stable), %.1f s", split, info["size"],
                 info["n_stable_traj"], info["n_traj"], seconds)
        if split == "train":
            fig = plot_V_histogram(data["V"], ctx.figure(f"{cfg.name}_V_histogram"))
            ctx.tracker.artifact(fig, "figures")
    ctx.write_metrics("generate", metrics)
    return metrics


def generate_split(ctx: Context, split: str) -> tuple[dict, dict, float]:
    """One split's box samples, resumable: the finished file if there is one, else the base
    file (no bisection points) or a new one, then the bisection points (training). Writes the
    file and its ``.json``; returns ``(data, info, seconds)``."""
    cfg, datasets = ctx.cfg, datasets_of(ctx)
    opts = datasets.split_options(split)
    opts.pop("box")
    bopts = datasets.boundary_options(split)
    path, base = datasets.path(split), datasets.path(split, base=True)
    data, done = finished_file(path, f"{split} set")
    t0 = time.perf_counter() - done
    if data is None:
        if base.exists():
            data = dict(np.load(base))
        else:
            data = build_dataset(ctx.system, datasets.box, shard_size=cfg.shard_size,
                                 progress=cfg.progress, folder=base.with_suffix(".shards"),
                                 batch_size=cfg.solver.batch_size,
                                 desc=f"generate: {split} set [{ctx.system.name}]",
                                 executor=ctx.executor(), **opts)
            data = {key: data[key] for key in ROW_KEYS}
            save_atomic(base, data)
            shutil.rmtree(base.with_suffix(".shards"), ignore_errors=True)
        if bopts:
            data = add_boundary_points(ctx.system, data, bopts["pairs"], bopts["steps"],
                                       datasets.box, seed=opts["seed"], alpha=opts["alpha"],
                                       state_path=path.with_suffix(".bisect.npz"),
                                       progress=cfg.progress, **datasets.labels)
            save_atomic(path, data)
    seconds = time.perf_counter() - t0
    kind = data["kind"]
    info = {
        "size": int(len(data["V"])),
        "n_traj": opts["n_traj"],
        "n_stable_traj": int((data["V"][kind == PointKind.SAMPLE] < 1).sum()),
        "n_traj_points": int((kind == PointKind.STABLE_TRAJ).sum()),
        "n_unstable_traj_points": int((kind == PointKind.UNSTABLE_TRAJ).sum()),
        "n_boundary_points": int((kind == PointKind.BOUNDARY).sum()),
        "n_V_equal_1": int((data["V"] >= 1).sum()),
        "k": opts["k"],
        "seed": opts["seed"],
        "hash": dataset_hash(data),
        "file": path.name,
    }
    path.with_suffix(".json").write_text(json.dumps({**info, "seconds": seconds}, indent=2) + "\n")
    return data, info, seconds


def model_dir(ctx: Context) -> Path:
    return ctx.outputs / "model"


@stage("train")
def run_train(ctx: Context) -> dict:
    """Train the model of ``model.kind`` on the training split (checked on ``val``) into
    :func:`model_dir`, draw its learning curves and network, export it if configured."""
    from zubov_exp.models import count_parameters, train_model
    from zubov_exp.plotting.training import plot_learning_curves, plot_network_diagram

    cfg, datasets = ctx.cfg, datasets_of(ctx)
    train, val = datasets.load("train"), datasets.load("val")
    low, high = datasets.region(train)
    out = model_dir(ctx)
    if out.exists():
        shutil.rmtree(out)
    common = dict(trainer=cfg.trainer, region_low=low, region_high=high,
                  alpha=cfg.zubov.alpha_value, progress=cfg.progress,
                  state_names=ctx.system.state_names, system_name=ctx.system.name, M=cfg.zubov.M)
    f_and_W = ctx.system.f_and_W if cfg.trainer.pde_weight > 0 else None
    t0 = time.perf_counter()
    if cfg.model.kind == "regressor":
        model, history = train_model(training_arrays(train), training_arrays(val),
                                     network=cfg.network, out_dir=out, f_and_W=f_and_W, **common)
        n_params, metrics = count_parameters(model.net), {}
    else:
        history, n_params, metrics = _train_composite(ctx, train, val, out, f_and_W, common)
    seconds = time.perf_counter() - t0
    (out / "config.yaml").write_text(_config_yaml(ctx))
    for ck in out.rglob("checkpoints"):  # weights are in model.pt
        shutil.rmtree(ck, ignore_errors=True)
    fig1 = plot_learning_curves(history, ctx.figure(f"{cfg.name}_learning_curves"))
    fig2 = plot_network_diagram(cfg.network.depth, cfg.network.width, ctx.system.dim,
                                ctx.figure(f"{cfg.name}_network"))
    for f in (fig1, fig2):
        ctx.tracker.artifact(f, "figures")
    metrics.update({
        "training_seconds": seconds,
        "n_parameters": int(n_params),
        "best_val_loss": float(history["best_val_loss"]),
        "initial_val_loss": float(history["initial_val_loss"]),
        "epochs_run": int(history["epochs_run"]),
        "train_hash": dataset_hash(train),
        "val_hash": dataset_hash(val),
    })
    if cfg.evaluate.export:
        if export_model(ctx, out):
            metrics["exported_to"] = str(cfg.evaluate.export)
    ctx.write_metrics("train", metrics)
    return metrics


def _train_composite(ctx: Context, train: dict, val: dict, out: Path, f_and_W,
                     common: dict) -> tuple[dict, int, dict]:
    """``model.kind=classifier_regressor``: the pair trained and calibrated on the samples of
    the ``calib`` split (:func:`~zubov_exp.models.train_composite`), the classifier's learning curves
    drawn; returns the regressor's history, the pair's parameter count and the metrics of
    the calibration."""
    from zubov_exp.models import count_parameters, train_composite
    from zubov_exp.plotting.training import plot_learning_curves

    cfg, mc = ctx.cfg, ctx.cfg.model
    calib = datasets_of(ctx).load("calib")
    model, history, clf_history = train_composite(
        training_arrays(train), training_arrays(val),
        training_arrays(calib, calib["kind"] == PointKind.SAMPLE),
        network=cfg.network, classifier_network=classifier_network(cfg), out_dir=out,
        classifier_trainer=mc.classifier_trainer or cfg.trainer, f_and_W=f_and_W,
        false_stable_target=mc.false_stable_target, threshold=mc.threshold,
        false_unstable_target=mc.false_unstable_target, **common)
    n_params = count_parameters(model.classifier.net) + count_parameters(model.regressor.net)
    fig = plot_learning_curves(clf_history, ctx.figure(f"{cfg.name}_learning_curves_classifier"),
                               title="Learning curves, stable/unstable classifier")
    ctx.tracker.artifact(fig, "figures")
    metrics = {"theta": model.theta,
               **{k: v for k, v in model.info.items() if k != "false_stable_target"},
               "classifier_best_val_loss": float(clf_history["best_val_loss"])}
    return history, n_params, metrics


def export_model(ctx: Context, model: Path) -> bool:
    """Copy the trained model folder to ``evaluate.export`` (relative: from ``paths.root``),
    replacing what is there; returns whether it did. An export into the committed ``models/``
    (the experiments' ``models/<name>``) happens only in a publishing run (the dvc.yaml
    stages, :attr:`Context.publish`): any other run keeps the model in its outputs folder and
    says so, so that trying an experiment never overwrites the shipped model."""
    export = ctx.cfg.evaluate.export
    dest = Path(ctx.cfg.paths.root) / export
    if not ctx.publish and ctx.cfg.paths.published_folder(dest) is not None:
        why = ("a profile never publishes" if ctx.cfg.profile else
               "paths.publish=true would export it, as the dvc stage does")
        log.info("model in %s, not exported to %s: %s", model, export, why)
        return False
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(model, dest)
    return True


def classifier_network(cfg: AppConfig) -> NetworkConfig:
    """The classifier's network: ``model.classifier`` (composed from the ``network`` group) or,
    if unset, ``network``; its output is always a sigmoid."""
    net = cfg.network if cfg.model.classifier is None else cfg.model.classifier
    return dataclasses.replace(net, output="sigmoid")


def _config_yaml(ctx: Context) -> str:
    from omegaconf import OmegaConf

    cfg = OmegaConf.to_container(OmegaConf.structured(ctx.cfg))
    cfg.pop("paths")  # machine-specific; not needed to rebuild the model
    return OmegaConf.to_yaml(cfg)


def evaluate_split(model, data: dict, level: float) -> dict:
    """Error statistics of ``model`` on one split, and its verdicts' confusion counts by the
    rule of ``predict_doa`` (a state outside the model's region is called unstable;
    ``verdict_n_outside_region`` counts them)."""
    from zubov_exp.metrics.regression import error_stats, split_rmse, verdict_confusion

    pred = model(data["x"])
    out = error_stats(pred, data["V"])
    confusion = verdict_confusion(pred, data["V"], level, in_region=model.in_region(data["x"]))
    out.update({f"verdict_{k}": v for k, v in confusion.items()})
    out.update(split_rmse(pred, data["V"], data["kind"]))
    inner = data["V"] < 0.99  # the part of the DOA the level curves show (H5, issue 11)
    out["rmse_stable_099"] = float(np.sqrt(np.mean((pred[inner] - data["V"][inner]) ** 2)))
    return out, pred


@stage("evaluate")
def run_evaluate(ctx: Context) -> dict:
    from zubov_exp.models import load_model
    from zubov_exp.plotting.training import plot_error_hist_box

    cfg, datasets = ctx.cfg, datasets_of(ctx)
    model = load_model(model_dir(ctx))
    metrics = {"level": cfg.evaluate.level}
    t_pred = None
    for split in ["val"] + (["test"] if cfg.data.test else []):
        data = datasets.load(split)
        t0 = time.perf_counter()
        stats, pred = evaluate_split(model, data, cfg.evaluate.level)
        t_pred = (time.perf_counter() - t0) / len(pred)
        metrics.update({f"{split}_{k}": v for k, v in stats.items()})
        if cfg.data.fault_on is not None:  # the fault-on part alone (also inside the above)
            part, _ = evaluate_split(model, datasets.load(split, "fault_on"), cfg.evaluate.level)
            metrics.update({f"{split}_fault_on_{k}": v for k, v in part.items()})
        if split == "val":
            fig = plot_error_hist_box(pred - data["V"], ctx.figure(f"{cfg.name}_error_hist_box"))
            ctx.tracker.artifact(fig, "figures")
    metrics["nn_seconds_per_point"] = t_pred
    if ctx.system.dim == 2:
        metrics.update(_levelcurves_nn(ctx, model))
    log.info("validation: RMSE %.4g, p25 %.3g, p75 %.3g, max |err| %.3g, false-stable rate %.4g",
             metrics["val_rmse"], metrics["val_p25"], metrics["val_p75"], metrics["val_max_abs"],
             metrics["val_verdict_false_stable_rate"])
    ctx.write_metrics("evaluate", metrics)
    return metrics


def _levelcurves_nn(ctx: Context, model) -> dict:
    """For 2-D systems: level curves of V_NN beside those of Algorithm 1 on the same grid."""
    from zubov_exp.plotting.zubov import plot_levelcurves_pair
    from zubov_exp.samplers import grid_2d

    lc = ctx.cfg.levelcurves
    X1, X2, pts = grid_2d(ctx.system.region, lc.n)
    V = algorithm1(ctx, pts, f"grid{lc.n}")["V"]
    V_nn = model(pts)
    boundary = ctx.system.limit_cycle() if hasattr(ctx.system, "limit_cycle") else None
    fig = plot_levelcurves_pair(X1, X2, V, V_nn, lc.levels, ctx.figure(f"{ctx.cfg.name}_levelcurves_nn"),
                                boundary=boundary, labels=ctx.system.state_names[:2])
    ctx.tracker.artifact(fig, "figures")
    err = V_nn - V
    stable_nn = (V_nn < ctx.cfg.evaluate.level) & model.in_region(pts)  # as predict_doa
    out = {"grid_rmse": float(np.sqrt(np.mean(err ** 2))),
           "grid_verdict_disagreement": float(np.mean(stable_nn != (V < 1)))}
    if boundary is not None:  # verdicts farther than the margin from the exact DOA boundary
        from zubov_exp.analysis import inside_curve, polyline_distance

        far = polyline_distance(pts, boundary) > lc.boundary_margin
        inside = inside_curve(pts, boundary)
        out["grid_n_outside_far"] = int((stable_nn & ~inside & far).sum())
        out["grid_n_inside_far_unstable"] = int((~stable_nn & inside & far).sum())
    return out


