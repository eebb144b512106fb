"""Algorithm 2 stages: ``generate`` (data sets), ``train`` (Lightning), ``evaluate``.

Files under ``outputs/<name>/``: ``data/<split>.npz`` (+ ``.json`` with sizes, seed, key),
``model/`` (the trained model). Figures and metrics go to :attr:`Context.figures`
(``paper_figures/`` in a publishing run, the dvc.yaml stages).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import shutil
import time
from pathlib import Path

import numpy as np

from zubov_exp.app.algorithm1 import algorithm1
from zubov_exp.app.context import Context
from zubov_exp.app.registry import stage
from zubov_exp.config import AppConfig
from zubov_exp.data.generate import build_dataset
from zubov_exp.data.shards import config_key, save_atomic
from zubov_exp.models.config import NetworkConfig
from zubov_exp.point_kinds import PointKind

log = logging.getLogger(__name__)


def _algorithm1_options(ctx: Context) -> dict:
    """The solver and Zubov settings that determine labels (alpha and batch size do not)."""
    kw = ctx.solver_kwargs()
    kw.pop("alpha")
    kw.pop("batch_size")
    return kw


def split_options(ctx: Context, split: str) -> dict:
    """Everything that determines one split's data (its file is keyed by their hash)."""
    dc = ctx.cfg.data
    train = split == "train"
    kw = _algorithm1_options(ctx)
    box = ctx.sampling_box()
    return dict(
        n_traj=dc.n_traj_train if (train and dc.n_traj_train is not None) else dc.n_traj,
        seed=dc.splits()[split], alpha=ctx.cfg.zubov.alpha_value,
        k=dc.k_train if (train and dc.k_train is not None) else dc.k, sampler=dc.sampler,
        record_n=dc.record_n, record_t=dc.record_t,
        unstable_points=dc.unstable_points_train if train else 0,
        box=[box.low.tolist(), box.high.tolist()], **kw)


def boundary_options(ctx: Context, split: str) -> dict:
    """Bisection points are added to the training split only (``data.boundary_pairs``)."""
    dc = ctx.cfg.data
    if split != "train" or dc.n_boundary_pairs == 0:
        return {}
    return {"pairs": dc.n_boundary_pairs, "steps": dc.boundary_steps}


def fault_on_options(ctx: Context, split: str) -> dict:
    """Everything that determines one split's fault-on part (``data.fault_on``; {} if unset)."""
    fo = ctx.cfg.data.fault_on
    if fo is None:
        return {}
    opts = split_options(ctx, split)
    for key in ("n_traj", "sampler", "box"):
        opts.pop(key)
    dc, train = ctx.cfg.data, split == "train"
    n, pairs = (fo.n_per_bus if train else fo.n_per_bus_eval), (fo.boundary_pairs if train else 0)
    if dc.fault_on_per_bus_max is not None:  # the small profile's caps
        n = min(n, dc.fault_on_per_bus_max)
    if dc.boundary_pairs_max is not None:
        pairs = min(pairs, dc.boundary_pairs_max)
    return dict(opts, buses=[int(b) for b in fo.buses],
                seed=int(config_key("fault_on", opts["seed"])[:8], 16), n_per_bus=n,
                boundary_pairs=pairs, boundary_steps=dc.boundary_steps, sampling=fo.sampling())


def fault_on_path(ctx: Context, split: str) -> Path:
    """``outputs/datasets/<system>-<split>-fault_on-<hash>.npz`` (keyed like :func:`data_path`)."""
    key = config_key(ctx.system.describe(), fault_on_options(ctx, split))
    return Path(ctx.cfg.paths.outputs) / "datasets" / f"{ctx.system.name}-{split}-fault_on-{key[:12]}.npz"


def data_path(ctx: Context, split: str, base: bool = False) -> Path:
    """``outputs/datasets/<system>-<split>-<hash>.npz``: runs with the same data share it.

    ``base``: the file without bisection points (shared by runs that differ only in those).
    """
    parts = [ctx.system.describe(), split_options(ctx, split)]
    extra = {} if base else boundary_options(ctx, split)
    key = config_key(*parts, extra) if extra else config_key(*parts)
    return Path(ctx.cfg.paths.outputs) / "datasets" / f"{ctx.system.name}-{split}-{key[:12]}.npz"


ROW_KEYS = ("x", "V", "kind", "traj", "t", "status")


def load_split(ctx: Context, split: str, part: str = "all") -> dict:
    """One split's rows: the box samples (``part="box"``), the fault-on ones (``"fault_on"``,
    empty without ``data.fault_on``) or both (``"all"``, the box rows first)."""
    if part not in ("all", "box", "fault_on"):
        raise ValueError(f"part must be 'all', 'box' or 'fault_on', got {part!r}")
    paths = {"box": data_path(ctx, split)}
    if ctx.cfg.data.fault_on is not None:
        paths["fault_on"] = fault_on_path(ctx, split)
    keep = list(paths) if part == "all" else [part] if part in paths else []
    parts = []
    for name in keep:
        if not paths[name].exists():
            stage = "generate" if name == "box" else "generate_fault_on"
            raise FileNotFoundError(f"no {split} data at {paths[name]}: run the '{stage}' stage first")
        parts.append(dict(np.load(paths[name])))
    if not parts:
        return {k: np.zeros((0, ctx.system.dim) if k == "x" else 0) for k in ROW_KEYS}
    if len(parts) == 1:
        return parts[0]
    return {k: np.concatenate([p[k] for p in parts]) for k in ROW_KEYS}


def dataset_hash(data: dict) -> str:
    h = hashlib.sha256()
    for k in ("x", "V", "kind"):
        h.update(np.ascontiguousarray(data[k]).tobytes())
    return h.hexdigest()[:16]


@stage("generate")
def run_generate(ctx: Context) -> dict:
    """Training, validation (and test) sets, generated independently with their own seeds."""
    from zubov_exp.plotting.training import plot_V_histogram

    cfg = ctx.cfg
    metrics = {}
    for split in cfg.data.splits():
        opts = split_options(ctx, split)
        opts.pop("box")
        bopts = boundary_options(ctx, split)
        path, base = data_path(ctx, split), data_path(ctx, split, base=True)
        data, done = finished_file(path, f"{split} set")
        t0 = time.perf_counter() - done
        if data is None:
            if base.exists():
                data = dict(np.load(base))
            else:
                data = build_dataset(ctx.system, ctx.sampling_box(), shard_size=cfg.shard_size,
                                     progress=cfg.progress, folder=base.with_suffix(".shards"),
                                     batch_size=cfg.solver.batch_size,
                                     desc=f"generate: {split} set [{ctx.system.name}]",
                                     executor=ctx.executor(), **opts)
                data = {key: data[key] for key in ("x", "V", "kind", "traj", "t", "status")}
                save_atomic(base, data)
                shutil.rmtree(base.with_suffix(".shards"), ignore_errors=True)
            if bopts:
                data = _add_boundary_points(ctx, data, bopts["pairs"], bopts["steps"], path, opts)
                save_atomic(path, data)
        seconds = time.perf_counter() - t0
        n_stable = int((data["V"][data["kind"] == PointKind.SAMPLE] < 1).sum())
        info = {
            "size": int(len(data["V"])),
            "n_traj": opts["n_traj"],
            "n_stable_traj": n_stable,
            "n_traj_points": int((data["kind"] == PointKind.STABLE_TRAJ).sum()),
            "n_unstable_traj_points": int((data["kind"] == PointKind.UNSTABLE_TRAJ).sum()),
            "n_boundary_points": int((data["kind"] == PointKind.BOUNDARY).sum()),
            "n_V_equal_1": int((data["V"] >= 1).sum()),
            "k": opts["k"],
            "seed": opts["seed"],
            "hash": dataset_hash(data),
            "file": path.name,
        }
        path.with_suffix(".json").write_text(json.dumps({**info, "seconds": seconds}, indent=2) + "\n")
        metrics.update({f"{split}_{key}": v for key, v in info.items()})
        metrics[f"{split}_seconds"] = seconds
        log.info("%s set: %d points (%d of %d trajectories stable), %.1f s", split, info["size"],
                 n_stable, opts["n_traj"], seconds)
        if split == "train":
            fig = plot_V_histogram(data["V"], ctx.figure(f"{cfg.name}_V_histogram"))
            ctx.tracker.artifact(fig, "figures")
    ctx.write_metrics("generate", metrics)
    return metrics


def finished_file(path: Path, what: str) -> tuple[dict | None, float]:
    """A data file a run finished before, and the seconds it took (its ``.json``), or
    ``(None, 0.0)`` when it is not there yet."""
    if not path.exists():
        return None, 0.0
    log.info("%s: reusing %s", what, path)
    return dict(np.load(path)), json.loads(path.with_suffix(".json").read_text()).get("seconds", 0.0)


def _add_boundary_points(ctx: Context, data: dict, pairs: int, steps: int, path: Path,
                         opts: dict, box=None) -> dict:
    """Bisection points between stable and unstable samples of this split (training); pairs
    are matched in ``box``'s normalised metric (default: the sampling box)."""
    from zubov_exp.data.boundary import bisect_boundary, pair_up

    sample = data["kind"] == PointKind.SAMPLE
    xs, V = data["x"][sample], data["V"][sample]
    if not (V < 1).any() or not (V >= 1).any():
        return data
    rng = np.random.default_rng(opts["seed"] + 7919)
    s, u = pair_up(xs[V < 1], xs[V >= 1], ctx.sampling_box() if box is None else box, pairs, rng)
    b = bisect_boundary(ctx.system, s, u, steps, alpha=opts["alpha"], progress=ctx.cfg.progress,
                        state_path=path.with_suffix(".bisect.npz"), **_algorithm1_options(ctx))
    n = len(b["V"])
    extra = {"x": b["x"], "V": b["V"], "kind": b["kind"], "traj": np.full(n, -1),
             "t": np.zeros(n), "status": np.full(n, -1, np.int8)}
    log.info("boundary: %d points from %d bisections of %d steps; final width median %.3g",
             n, pairs, steps, float(np.median(b["width"])))
    return {k: np.concatenate([data[k], extra[k]]) for k in data}


def model_region(ctx: Context, train: dict) -> tuple[np.ndarray, np.ndarray]:
    """The model's region box (input scaling, ``region_low/high``): the sampling box, grown
    to the training samples when ``data.fault_on`` puts some outside it."""
    box = ctx.sampling_box()
    if ctx.cfg.data.fault_on is None:
        return box.low, box.high
    xs = train["x"][train["kind"] == PointKind.SAMPLE]
    return np.minimum(box.low, xs.min(0)), np.maximum(box.high, xs.max(0))


def model_dir(ctx: Context) -> Path:
    return ctx.outputs / "model"


def _subset(data: dict, mask: np.ndarray | None = None) -> dict:
    """The arrays training needs, optionally restricted to the rows in ``mask``."""
    if mask is None:
        return {k: data[k] for k in ("x", "V", "kind")}
    return {k: data[k][mask] for k in ("x", "V", "kind")}


@stage("train")
def run_train(ctx: Context) -> dict:
    from zubov_exp.models import count_parameters, train_model
    from zubov_exp.plotting.training import plot_learning_curves, plot_network_diagram

    cfg = ctx.cfg
    train, val = load_split(ctx, "train"), load_split(ctx, "val")
    low, high = model_region(ctx, train)
    out = model_dir(ctx)
    if out.exists():
        shutil.rmtree(out)
    common = dict(trainer=cfg.trainer, region_low=low, region_high=high,
                  alpha=cfg.zubov.alpha_value, progress=cfg.progress,
                  state_names=ctx.system.state_names, system_name=ctx.system.name, M=cfg.zubov.M)
    f_and_W = ctx.system.f_and_W if cfg.trainer.pde_weight > 0 else None
    t0 = time.perf_counter()
    metrics = {}
    if cfg.model.kind == "regressor":
        model, history = train_model(_subset(train), _subset(val), network=cfg.network,
                                     out_dir=out, f_and_W=f_and_W, **common)
        n_params = count_parameters(model.net)
    else:
        from zubov_exp.models.composite import CompositeModel, calibrate_false_unstable, calibrate_threshold

        stable_tr, stable_va = train["V"] < 1, val["V"] < 1
        reg, history = train_model(_subset(train, stable_tr), _subset(val, stable_va),
                                   network=cfg.network, out_dir=out / "regressor", f_and_W=f_and_W,
                                   **common)
        clf_net = classifier_network(cfg)
        label = lambda d: {**d, "V": (d["V"] >= 1).astype(np.float64)}  # noqa: E731
        clf_trainer = cfg.model.classifier_trainer or cfg.trainer
        clf, clf_history = train_model(label(_subset(train)), label(_subset(val)),
                                       network=clf_net, out_dir=out / "classifier",
                                       **{**common, "trainer": clf_trainer})
        calib = load_split(ctx, "calib")
        samples = calib["kind"] == PointKind.SAMPLE
        unstable = samples & (calib["V"] >= 1)
        score = clf(calib["x"][unstable])
        calibrated = calibrate_threshold(score, cfg.model.false_stable_target)
        theta = calibrated if cfg.model.threshold is None else cfg.model.threshold
        extra = {}
        if cfg.model.false_unstable_target is not None:  # config: then threshold is null
            score_stable = clf(calib["x"][samples & (calib["V"] < 1)])
            theta = calibrate_false_unstable(score_stable, cfg.model.false_unstable_target)
            extra = {"false_unstable_target": cfg.model.false_unstable_target,
                     "calib_false_unstable_rate": float(np.mean(score_stable > theta)),
                     "n_calib_stable": int(score_stable.size)}
        model = CompositeModel(clf, reg, theta, {
            "false_stable_target": cfg.model.false_stable_target, "calibrated_theta": calibrated,
            "calib_false_stable_rate": float(np.mean(score <= theta)),
            "n_calib_unstable": int(unstable.sum()), **extra})
        (out / "composite.json").write_text(json.dumps({"theta": theta, **model.info}, indent=2) + "\n")
        n_params = count_parameters(clf.net) + count_parameters(reg.net)
        fig = plot_learning_curves(clf_history, ctx.figure(f"{cfg.name}_learning_curves_classifier"),
                                   title="Learning curves, stable/unstable classifier")
        ctx.tracker.artifact(fig, "figures")
        metrics.update({"theta": theta, "calibrated_theta": calibrated,
                        "calib_false_stable_rate": model.info["calib_false_stable_rate"],
                        "classifier_best_val_loss": float(clf_history["best_val_loss"]),
                        "n_calib_unstable": int(unstable.sum()), **extra})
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

    cfg = ctx.cfg
    model = load_model(model_dir(ctx))
    metrics = {"level": cfg.evaluate.level}
    t_pred = None
    for split in ["val"] + (["test"] if cfg.data.test else []):
        data = load_split(ctx, split)
        t0 = time.perf_counter()
        stats, pred = evaluate_split(model, data, cfg.evaluate.level)
        t_pred = (time.perf_counter() - t0) / len(pred)
        metrics.update({f"{split}_{k}": v for k, v in stats.items()})
        if cfg.data.fault_on is not None:  # the fault-on part alone (also inside the above)
            part, _ = evaluate_split(model, load_split(ctx, split, "fault_on"), cfg.evaluate.level)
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


