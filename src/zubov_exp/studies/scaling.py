"""Theorem 3 put to the test: how V_NN's error grows with the number of machines and neurons.

``python -m zubov_exp.studies.scaling [--small] [--executor dask]`` (stage ``scaling``).

Theorem 3 of Kang, Sun & Xu (``thm_compositional``) says that for an ``m``-machine power
system some tanh network with ``n`` neurons approximates ``V`` within
``(C1 m^2 + C2) m / sqrt(n)`` on a bounded region ``R``: polynomial (at most cubic) in ``m``,
rate ``n^-1/2`` in the neurons. This study measures both rates for networks that training
actually finds:

- **Grids**: :data:`GRIDS` (``m`` = 3, 4, 5, 10, 29, 48) in the no-slip notion, plus NE39 in
  the paper's resync notion as the reference point; ``R`` per machine is NE39's (+-1.5 rad/s,
  +-0.4 pi rad around the equilibrium, the :class:`~zubov_exp.systems.SwingGrid` default).
- **Labels**: Algorithm 1 (``M`` = :data:`M`, ``alpha`` = 20 / M) on uniform samples of ``R``
  plus :data:`K_POINTS` points along every stable trajectory (``build_dataset``, resumable
  shards under ``<outputs>/scaling/data/``). Two training budgets per grid, the small one the
  first trajectories of the large one (nested, so a difference between them is data, not a
  different draw); validation on fresh trajectories of another seed.
- **Networks**: one recipe for all ``m`` (:data:`DEPTH` hidden tanh layers of each width in
  :data:`WIDTHS`, ``angle_trig`` input, Adam with cosine decay for a fixed number of epochs,
  the training set as the checkpoint monitor so that validation stays untouched).
- **Scores** on the validation set: RMSE, 99th percentile and max of ``|V_NN - V|`` over all its
  points (samples and trajectory points), and false stable / false unstable at ``V_NN``
  level :data:`LEVEL` on its uniform samples (Algorithm 1 as truth).
- **Fits** (:func:`fit_power_law`, :func:`fit_semilog`, :func:`fit_curvature`): log RMSE
  against log m at each fixed ``n`` (the bound allows slope 3; an exponential bends upward
  on log-log, so a quadratic term in log m and the AIC of a semi-log fit test it), and
  against log n at each fixed m (the bound's rate is -1/2).

Each member (grid, budget, width) writes ``<outputs>/scaling/members/<name>.json`` when it is
done and is skipped on a rerun with the same settings, so an interrupted study resumes. The
best large-budget WECC network is shipped as ``models/wecc`` (weights, ``model.json`` and a
``config.yaml`` naming the system ``wecc`` in the no-slip notion, which ``python -m
zubov_exp.certify`` reads). ``--small``: three small grids, tiny budgets, nothing shipped into
``models/``; ``ZUBOV_EXP_PROFILE=small`` (the small profile) implies it, with the profile's
folders (``outputs/small/``).
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from zubov_exp.paths import REPO_ROOT
from zubov_exp.profile import figures_root, is_small, output_path, outputs_root
from zubov_exp.studies.common import parser

#: the grids of the study, in the no-slip notion (``conf/system/<name>.yaml``)
GRIDS = ("wscc9", "kundur", "ieee14", "ne39", "wecc", "npcc")
#: the paper's reference point: NE39 in its own (resync) notion
REFERENCE = (("ne39", "resync"),)
#: the grid whose best large-budget network is shipped (``models/wecc``)
SHIP_GRID = "wecc"
DEPTH = 2
WIDTHS = (8, 16, 32, 64, 128)
LEVEL = 0.99
M = 250.0
K_POINTS = 4
#: grids whose validation samples are (almost) all of one class have a trivial V on R
#: (V = 1 nearly everywhere): they are scored but left out of the fits in m
MIN_CLASS_FRACTION = 0.01


@dataclass(frozen=True)
class Budget:
    """The sizes of one run of the study (stated in the JSON)."""

    n_train: tuple = (1000, 3000)  # training trajectories: the small budget, then the large one
    n_val: int = 1000              # fresh validation trajectories
    epochs: int = 60               # Adam epochs, the same for every member
    batch_size: int = 256
    lr: float = 3.0e-3
    train_seed: int = 2700
    val_seed: int = 2701
    net_seed: int = 0


FULL = Budget()
SMALL = Budget(n_train=(40, 100), n_val=60, epochs=3)
SMALL_GRIDS = ("kundur", "ieee14", "ne39")
SMALL_WIDTHS = (8, 32, 128)


# ------------------------------------------------------------------------------ the fits

def _ols(X: np.ndarray, y: np.ndarray) -> dict:
    """Least squares ``y ~ X b`` with standard errors and a t-interval for each coefficient."""
    n, k = X.shape
    if n <= k:
        raise ValueError(f"a fit of {k} coefficients needs more than {k} points, got {n}")
    b, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ b
    dof = n - k
    rss = float(resid @ resid)
    s2 = rss / dof
    cov = s2 * np.linalg.inv(X.T @ X)
    se = np.sqrt(np.diag(cov))
    t = float(stats.t.ppf(0.975, dof))
    # AIC of a Gaussian model of y (k coefficients + the variance); rss = 0 would be -inf
    aic = float(n * np.log(max(rss, 1e-300) / n) + 2 * (k + 1))
    return {"coef": b, "se": se, "t": t, "dof": dof, "resid": resid, "rss": rss, "aic": aic}


def _check_xy(x, y, what: str) -> tuple[np.ndarray, np.ndarray]:
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if x.ndim != 1 or x.shape != y.shape:
        raise ValueError(f"{what}: x and y must be 1-d arrays of one length, got shapes "
                         f"{x.shape} and {y.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and np.all(x > 0) and np.all(y > 0)):
        raise ValueError(f"{what}: x and y must be finite and positive (logs are taken), got "
                         f"x={x.tolist()}, y={y.tolist()}")
    return x, y


def fit_power_law(x, y) -> dict:
    """Fit ``y = a x^slope`` by least squares of ``log y`` on ``log x``.

    Returns ``slope``, its standard error and 95 % interval ``ci95`` (Student t with ``n - 2``
    degrees of freedom), ``intercept`` (``log a``), ``residuals`` (of ``log y``, in the order
    of ``x``), ``rss``, ``aic`` (Gaussian, on ``log y``: comparable with :func:`fit_semilog`'s)
    and ``n``. Needs at least 3 points.
    """
    x, y = _check_xy(x, y, "fit_power_law")
    f = _ols(np.column_stack([np.ones_like(x), np.log(x)]), np.log(y))
    slope, se = float(f["coef"][1]), float(f["se"][1])
    return {"slope": slope, "se": se, "ci95": [slope - f["t"] * se, slope + f["t"] * se],
            "intercept": float(f["coef"][0]), "residuals": f["resid"].tolist(),
            "rss": f["rss"], "aic": f["aic"], "n": int(x.size)}


def fit_semilog(x, y) -> dict:
    """Fit ``y = a exp(rate x)`` (exponential growth) by least squares of ``log y`` on ``x``:
    ``rate`` with its 95 % interval, ``residuals``, ``rss`` and ``aic`` on ``log y``."""
    x, y = _check_xy(x, y, "fit_semilog")
    f = _ols(np.column_stack([np.ones_like(x), x]), np.log(y))
    rate, se = float(f["coef"][1]), float(f["se"][1])
    return {"rate": rate, "se": se, "ci95": [rate - f["t"] * se, rate + f["t"] * se],
            "intercept": float(f["coef"][0]), "residuals": f["resid"].tolist(),
            "rss": f["rss"], "aic": f["aic"], "n": int(x.size)}


def fit_curvature(x, y) -> dict:
    """``log y = a + b log x + c (log x)^2``: ``c`` with its 95 % interval. A power law has
    ``c = 0``; an exponential in ``x`` bends upward on log-log (``c > 0``). Needs 4 points."""
    x, y = _check_xy(x, y, "fit_curvature")
    lx = np.log(x)
    f = _ols(np.column_stack([np.ones_like(lx), lx, lx ** 2]), np.log(y))
    c, se = float(f["coef"][2]), float(f["se"][2])
    return {"c": c, "se": se, "ci95": [c - f["t"] * se, c + f["t"] * se], "n": int(x.size)}


def growth_test(x, y) -> dict:
    """Power law against exponential for ``y(x)``: both fits, ``delta_aic`` = AIC(exponential)
    - AIC(power law) (positive: the power law fits better; > 2 is the usual bar), the
    log-log curvature and a verdict."""
    pw, ex = fit_power_law(x, y), fit_semilog(x, y)
    out = {"power_law": pw, "exponential": ex, "delta_aic": ex["aic"] - pw["aic"]}
    if len(x) >= 4:
        out["curvature"] = fit_curvature(x, y)
    d = out["delta_aic"]
    out["verdict"] = ("power law" if d > 2 else "exponential" if d < -2 else "undecided")
    return out


# ------------------------------------------------------------------------------ the members

def member_name(grid: str, stability: str, n_train: int, width: int) -> str:
    return f"{grid}_{stability}_n{n_train}_w{width}"


def _systems(small: bool) -> list[tuple[str, str]]:
    grids = SMALL_GRIDS if small else GRIDS
    return [(g, "no_slip") for g in grids] + ([] if small else list(REFERENCE))


def label_sets(system, budget: Budget, folder: Path, executor=None, progress: bool = True):
    """The training set (large budget) and the validation set of one grid, resumable."""
    from zubov_exp.data.generate import build_dataset

    common = dict(alpha=None, k=K_POINTS, M=M, progress=progress, executor=executor)
    train = build_dataset(system, system.region, n_traj=max(budget.n_train),
                          seed=budget.train_seed, folder=folder / "train",
                          desc=f"labels [{system.name} {system.stability}, train]", **common)
    val = build_dataset(system, system.region, n_traj=budget.n_val, seed=budget.val_seed,
                        folder=folder / "val",
                        desc=f"labels [{system.name} {system.stability}, val]", **common)
    return train, val


def label_cost(data: dict) -> dict:
    """Algorithm 1's cost of a data set from its rows' recorded wall times."""
    from zubov_exp.point_kinds import PointKind

    s = data["kind"] == PointKind.SAMPLE
    n = int(s.sum())
    # every row of a shard carries the shard's Algorithm 1 time / its number of samples
    seconds = float(data["wall_time"][s].sum())
    return {"n_trajectories": n, "label_seconds": seconds,
            "labels_per_second": n / seconds if seconds > 0 else float("nan")}


def label_stats(val: dict) -> dict:
    """How the validation samples' labels spread: the stable share of R and, of the stable
    samples, the share with ``V`` above the verdict level (where no ``V_NN`` can call them
    stable at that level) and their median ``V``."""
    from zubov_exp.point_kinds import PointKind

    V = val["V"][val["kind"] == PointKind.SAMPLE]
    stable = V[V < 1]
    return {"val_stable_fraction": float(np.mean(V < 1)),
            "val_stable_V_above_level": float(np.mean(stable > LEVEL)) if stable.size else float("nan"),
            "val_stable_median_V": float(np.median(stable)) if stable.size else float("nan")}


def score(model, val: dict) -> dict:
    """Errors of ``model`` on the validation rows and its verdicts on the uniform samples."""
    from zubov_exp.metrics.regression import error_stats, verdict_confusion
    from zubov_exp.point_kinds import PointKind

    pred = model(val["x"])
    err = np.abs(pred - val["V"])
    st = error_stats(pred, val["V"])
    s = val["kind"] == PointKind.SAMPLE
    conf = verdict_confusion(pred[s], val["V"][s], LEVEL)
    return {"rmse": st["rmse"], "p99_abs_error": float(np.percentile(err, 99)),
            "max_abs_error": st["max_abs"], "n_val_points": st["n"],
            "rmse_samples": error_stats(pred[s], val["V"][s])["rmse"],
            "false_stable": conf["false_stable_rate"], "false_unstable": conf["false_unstable_rate"],
            "confusion": {k: conf[k] for k in ("tp", "fp", "fn", "tn", "n", "level")}}


def train_member(system, train: dict, val: dict, n_train: int, width: int, budget: Budget,
                 out_dir: Path) -> dict:
    """One network of the study: ``DEPTH`` x ``width`` on the first ``n_train`` trajectories."""
    from zubov_exp.models import NetworkConfig, TrainerConfig, train_model

    keep = train["traj"] < n_train
    sub = {k: train[k][keep] for k in ("x", "V", "kind")}
    net = NetworkConfig(name=f"scaling_{DEPTH}x{width}", depth=DEPTH, width=width,
                        input="angle_trig").for_system(system)
    trainer = TrainerConfig(name="scaling", lr=budget.lr, lr_min=budget.lr / 100,
                            batch_size=budget.batch_size, max_epochs=budget.epochs,
                            early_stopping_patience=None, seed=budget.net_seed)
    t0 = time.perf_counter()
    # the training set is the checkpoint monitor: the validation set stays fresh
    model, hist = train_model(sub, sub, network=net, trainer=trainer,
                              region_low=system.region.low, region_high=system.region.high,
                              out_dir=out_dir, alpha=20.0 / M, progress=False,
                              state_names=system.state_names, system_name=system.name, M=M)
    seconds = time.perf_counter() - t0
    shutil.rmtree(out_dir / "checkpoints", ignore_errors=True)
    return {"n_train": int(n_train), "n_train_points": int(keep.sum()), "width": int(width),
            "depth": DEPTH, "n_neurons": DEPTH * int(width),
            "n_parameters": int(sum(p.numel() for p in model.net.parameters())),
            "training_seconds": seconds, "train_rmse": float(np.sqrt(hist["best_val_loss"])),
            "epochs": budget.epochs, "net_seed": budget.net_seed,
            "train_seed": budget.train_seed, "val_seed": budget.val_seed,
            **score(model, val)}


def settings_key(grid: str, stability: str, budget: Budget) -> str:
    from zubov_exp.data.shards import config_key

    return config_key(grid, stability, asdict(budget), DEPTH, M, K_POINTS, LEVEL)


def run_members(args, budget: Budget, widths, executor=None) -> list[dict]:
    """Every (grid, budget, width) member; a member whose JSON exists with the same settings
    is read, not recomputed."""
    from tqdm import tqdm

    import zubov_exp as zx

    root = args.outputs / "scaling"
    systems = _systems(args.small)
    todo = [(g, s, n, w) for g, s in systems for n in budget.n_train for w in widths]
    points, bar = [], tqdm(total=len(todo), desc="scaling members", unit="net")
    for grid, stability in systems:
        key = settings_key(grid, stability, budget)
        files = {(n, w): root / "members" / f"{member_name(grid, stability, n, w)}.json"
                 for n in budget.n_train for w in widths}

        def done(p: Path, key: str = key) -> dict | None:
            if p.is_file():
                rec = json.loads(p.read_text())
                if rec.get("settings_key") == key:
                    return rec
            return None

        have = {nw: done(p) for nw, p in files.items()}
        system = zx.load_system(grid, stability=stability)
        # finished shards are read, not recomputed: the label statistics cost a load
        train, val = label_sets(system, budget, root / "data" / f"{grid}_{stability}",
                                executor=executor, progress=not all(have.values()))
        cost, labels = label_cost(train), label_stats(val)
        if all(have.values()):
            points += [{**rec, **labels} for rec in have.values()]
            bar.update(len(have))
            continue
        for (n, w), p in files.items():
            rec = have[(n, w)]
            if rec is None:
                bar.set_postfix_str(f"{grid} {stability} n={n} w={w}")
                rec = {"grid": grid, "stability": stability, "m": system.dim // 2,
                       "dim": system.dim, **cost, **labels,
                       **train_member(system, train, val, n, w, budget,
                                      root / "models" / member_name(grid, stability, n, w)),
                       "settings_key": key}
                p.parent.mkdir(parents=True, exist_ok=True)
                p.write_text(json.dumps(rec, indent=2) + "\n")
            points.append(rec)
            bar.update(1)
    bar.close()
    return points


# ------------------------------------------------------------------------------ fits of the study

def _in_m_fit(p: dict) -> bool:
    f = p["val_stable_fraction"]
    return p["stability"] == "no_slip" and MIN_CLASS_FRACTION <= f <= 1 - MIN_CLASS_FRACTION


def study_fits(points: list[dict], budget: Budget, widths) -> dict:
    """log RMSE against log m (each width, large budget) and against log n (each grid)."""
    large = [p for p in points if p["n_train"] == max(budget.n_train)]
    by_n, excluded = [], sorted({(p["grid"], p["m"]) for p in large
                                 if p["stability"] == "no_slip" and not _in_m_fit(p)})
    for w in widths:
        ps = sorted((p for p in large if p["width"] == w and _in_m_fit(p)), key=lambda p: p["m"])
        if len(ps) >= 3:
            m, e = [p["m"] for p in ps], [p["rmse"] for p in ps]
            by_n.append({"n_neurons": DEPTH * w, "grids": [p["grid"] for p in ps], "m": m,
                         "rmse": e, **growth_test(m, e)})
    by_grid = []
    for grid, stab in sorted({(p["grid"], p["stability"]) for p in large}):
        for n_train in budget.n_train:
            ps = sorted((p for p in points if p["grid"] == grid and p["stability"] == stab
                         and p["n_train"] == n_train), key=lambda p: p["n_neurons"])
            if len(ps) >= 3:
                n, e = [p["n_neurons"] for p in ps], [p["rmse"] for p in ps]
                by_grid.append({"grid": grid, "stability": stab, "m": ps[0]["m"], "n_train": n_train,
                                "constant_V": stab == "no_slip" and not _in_m_fit(ps[0]),
                                "n_neurons": n, "rmse": e, **fit_power_law(n, e)})
    out = {"m": {"metric": "rmse", "n_train": max(budget.n_train),
                 "excluded_grids": [{"grid": g, "m": m} for g, m in excluded],
                 "excluded_because": f"validation samples less than {MIN_CLASS_FRACTION:.0%} "
                                     "stable or unstable: V is (almost) constant on R",
                 "by_n_neurons": by_n},
           "n_neurons": {"metric": "rmse", "by_grid": by_grid}}
    # the headline entries: the widest network in m; in n the shipped grid, else the largest
    # grid whose V is not constant on R
    if by_n:
        head = by_n[-1]
        out["m"].update({k: head[k] for k in ("n_neurons",)})
        out["m"].update({"slope": head["power_law"]["slope"], "ci95": head["power_law"]["ci95"],
                         "delta_aic": head["delta_aic"], "verdict": head["verdict"]})
    big = [f for f in by_grid if f["n_train"] == max(budget.n_train) and f["stability"] == "no_slip"
           and not f["constant_V"]]
    if big:
        head = next((f for f in big if f["grid"] == SHIP_GRID), max(big, key=lambda f: f["m"]))
        out["n_neurons"].update({"grid": head["grid"], "m": head["m"], "slope": head["slope"],
                                 "ci95": head["ci95"]})
    return out


# ------------------------------------------------------------------------------ shipping, figures

def ship(points: list[dict], args, budget: Budget, dest: Path) -> dict | None:
    """Copy the best large-budget network of :data:`SHIP_GRID` (else of the largest grid) to
    ``dest`` with a ``config.yaml`` that the certify CLI reads; mark its point ``shipped``."""
    import yaml
    from omegaconf import OmegaConf

    from zubov_exp.systems.registry import system_config

    cands = [p for p in points if p["stability"] == "no_slip" and p["n_train"] == max(budget.n_train)]
    if not cands:
        return None
    grid = SHIP_GRID if any(p["grid"] == SHIP_GRID for p in cands) else max(cands, key=lambda p: p["m"])["grid"]
    best = min((p for p in cands if p["grid"] == grid), key=lambda p: p["rmse"])
    src = args.outputs / "scaling" / "models" / member_name(grid, "no_slip", best["n_train"], best["width"])
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    for f in ("model.pt", "model.json", "history.json"):
        if (src / f).exists():
            shutil.copy2(src / f, dest / f)
    system = OmegaConf.to_container(system_config(grid), resolve=True)
    system["stability"] = "no_slip"
    cfg = {"name": grid, "study": "scaling (python -m zubov_exp.studies.scaling)",
           "system": system, "zubov": {"M": M, "alpha": 20.0 / M},
           "network": {"depth": DEPTH, "width": best["width"], "input": "angle_trig"},
           "data": {"n_traj_train": best["n_train"], "k": K_POINTS, "train_seed": budget.train_seed,
                    "n_traj_val": budget.n_val, "val_seed": budget.val_seed},
           "trainer": {"epochs": budget.epochs, "lr": budget.lr, "batch_size": budget.batch_size,
                       "seed": budget.net_seed}}
    (dest / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    for p in points:
        p["shipped"] = p is best
    return {"grid": grid, "width": best["width"], "n_train": best["n_train"], "folder": str(dest)}


def _plain_ticks(ax, values) -> None:
    """Ticks at the measured values of a log axis, written as plain numbers."""
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter

    ax.xaxis.set_major_locator(FixedLocator(values))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_locator(NullLocator())


def plot(points: list[dict], fits: dict, budget: Budget, widths, figures: Path) -> list[Path]:
    from zubov_exp.plotting.style import new_figure, save

    nos = [p for p in points if p["stability"] == "no_slip"]
    cmap = __import__("matplotlib").colormaps["viridis"]
    fig, (ax, axr) = new_figure(nrows=2, figsize=(6.4, 6.4), sharex=True,
                                gridspec_kw={"height_ratios": [3, 1.3]})
    for i, w in enumerate(widths):
        c = cmap(i / max(len(widths) - 1, 1))
        for n_train, ls in zip(budget.n_train, ("--", "-")):
            ps = sorted((p for p in nos if p["width"] == w and p["n_train"] == n_train),
                        key=lambda p: p["m"])
            ax.plot([p["m"] for p in ps], [p["rmse"] for p in ps], ls, marker="o", color=c,
                    ms=4, label=f"n = {DEPTH * w}" if n_train == max(budget.n_train) else None)
    ref = [p for p in points if p["stability"] == "resync" and p["n_train"] == max(budget.n_train)]
    if ref:
        ax.plot([p["m"] for p in ref], [p["rmse"] for p in ref], "x", color="k",
                label="NE39 resync")
    for f in fits["m"]["by_n_neurons"]:
        c = cmap(widths.index(f["n_neurons"] // DEPTH) / max(len(widths) - 1, 1))
        m = np.array(f["m"], dtype=float)
        pw = f["power_law"]
        ax.plot(m, np.exp(pw["intercept"]) * m ** pw["slope"], ":", color=c, lw=1)
        axr.plot(m, pw["residuals"], "o-", color=c, ms=3)
    axr.axhline(0, color="0.5", lw=0.8)
    ax.set(xscale="log", yscale="log", ylabel="validation RMSE of V_NN",
           title=f"Error against machines (depth {DEPTH}; solid {max(budget.n_train)}, "
                 f"dashed {min(budget.n_train)} trajectories)")
    axr.set(xscale="log", xlabel="machines m", ylabel="log-log residual")
    _plain_ticks(axr, sorted({p["m"] for p in points}))
    ax.legend(fontsize=7, ncol=2)
    paths = [save(fig, figures / "scaling_vs_m.png")]

    fig, ax = new_figure(figsize=(6.4, 4.4))
    systems = sorted({(p["grid"], p["stability"], p["m"]) for p in points}, key=lambda t: (t[2], t[1]))
    for i, (g, s, m) in enumerate(systems):
        c = cmap(i / max(len(systems) - 1, 1))
        for n_train, ls in zip(budget.n_train, ("--", "-")):
            ps = sorted((p for p in points if p["grid"] == g and p["stability"] == s
                         and p["n_train"] == n_train), key=lambda p: p["n_neurons"])
            ax.plot([p["n_neurons"] for p in ps], [p["rmse"] for p in ps], ls, marker="o", ms=4,
                    color=c if s == "no_slip" else "k",
                    label=f"{g} (m = {m}){'' if s == 'no_slip' else ', resync'}"
                    if n_train == max(budget.n_train) else None)
    n = np.array([DEPTH * w for w in widths], dtype=float)
    top = max(p["rmse"] for p in points)
    ax.plot(n, top * (n / n[0]) ** -0.5, color="0.6", lw=2, alpha=0.6, label="slope -1/2 (Theorem 3)")
    ax.set(xscale="log", yscale="log", xlabel="neurons n", ylabel="validation RMSE of V_NN",
           title=f"Error against neurons (solid {max(budget.n_train)}, dashed "
                 f"{min(budget.n_train)} trajectories)")
    _plain_ticks(ax, [DEPTH * w for w in widths])
    ax.legend(fontsize=7, ncol=2)
    paths.append(save(fig, figures / "scaling_vs_neurons.png"))
    return paths


def main(argv: list[str] | None = None) -> dict:
    ap = parser(__doc__)
    ap.add_argument("--small", action="store_true",
                    help=f"toy size: grids {list(SMALL_GRIDS)}, {SMALL.n_train} / {SMALL.n_val} "
                         f"trajectories, widths {list(SMALL_WIDTHS)}, {SMALL.epochs} epochs; "
                         f"the model goes to <outputs>/scaling/shipped, not models/")
    ap.add_argument("--ship", type=Path, default=None,
                    help="folder of the shipped model (default models/wecc; --small: "
                         "<outputs>/scaling/shipped)")
    ap.add_argument("--executor", choices=["serial", "dask"], default="serial",
                    help="where Algorithm 1's shards run (dask: a 2-worker LocalCluster)")
    ap.add_argument("--threads", type=int, default=1,
                    help="torch threads of this process (default 1: the cores are shared)")
    if is_small():  # the small profile: toy size, the profile's folders (never models/)
        ap.set_defaults(small=True, figures=figures_root(), outputs=outputs_root())
    args = ap.parse_args(argv)
    args.figures, args.outputs = output_path(args.figures), output_path(args.outputs)
    args.ship = None if args.ship is None else output_path(args.ship)
    if args.threads < 1:
        ap.error(f"--threads must be at least 1, got {args.threads}")
    import torch

    torch.set_num_threads(args.threads)
    budget, widths = (SMALL, SMALL_WIDTHS) if args.small else (FULL, WIDTHS)
    dest = args.ship or (args.outputs / "scaling" / "shipped" if args.small
                         else REPO_ROOT / "models" / SHIP_GRID)
    executor = None
    if args.executor == "dask":
        from zubov_exp.executors import make_executor

        executor, _ = make_executor({"name": "dask", "n_workers": 2, "threads_per_worker": 1})
    t0 = time.perf_counter()
    try:
        points = run_members(args, budget, widths, executor=executor)
    finally:
        if executor is not None:
            executor.close()
    fits = study_fits(points, budget, widths)
    shipped = ship(points, args, budget, dest)
    for p in points:
        p.setdefault("shipped", False)
        p.pop("settings_key", None)
    cost = {}
    for p in points:
        cost.setdefault(f"{p['grid']}_{p['stability']}", {
            "m": p["m"], "labels_per_second": p["labels_per_second"],
            "label_seconds": p["label_seconds"], "training_seconds": 0.0})
        cost[f"{p['grid']}_{p['stability']}"]["training_seconds"] += p["training_seconds"]
    out = {"theorem": "thm_compositional: error <= (C1 m^2 + C2) m / sqrt(n)",
           "budget": {**asdict(budget), "n_train": list(budget.n_train), "k_points": K_POINTS,
                      "M": M, "alpha": 20.0 / M, "depth": DEPTH, "widths": list(widths),
                      "level": LEVEL, "region": "per machine +-1.5 rad/s, +-0.4 pi rad (NE39's)",
                      "executor": args.executor, "small": bool(args.small)},
           "cost": cost, "shipped": shipped, "fits": fits, "points": points,
           "wall_seconds_this_run": time.perf_counter() - t0}
    path = args.figures / "metrics" / "scaling" / "scaling.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2) + "\n")
    plot(points, fits, budget, list(widths), args.figures)
    print(f"scaling: {len(points)} points -> {path}")
    if "slope" in fits["m"]:
        print(f"  log RMSE vs log m at n = {fits['m']['n_neurons']}: slope {fits['m']['slope']:.3f} "
              f"{np.round(fits['m']['ci95'], 3).tolist()}, verdict {fits['m']['verdict']}")
    if "slope" in fits["n_neurons"]:
        print(f"  log RMSE vs log n at {fits['n_neurons']['grid']}: slope "
              f"{fits['n_neurons']['slope']:.3f} {np.round(fits['n_neurons']['ci95'], 3).tolist()}")
    return out


if __name__ == "__main__":
    main()
