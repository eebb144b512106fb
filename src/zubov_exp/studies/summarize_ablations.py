"""Summarise the four ablation sweeps of Algorithm 2 on NE39 (experiments/ablations/README.md).

Reads ``<metrics>/abl_*/{generate,train,evaluate}.json`` (written by the multiruns of
``conf/experiment/ablation_{alpha,M,size,data}.yaml``; the swept values are read back from
the run names) and writes ``<figures>/ablation_{alpha,M,size,data}.png`` and
``<metrics>/ablations.json``: one row per member, and for the data-size sweep the OLS fit
``log RMSE = a + b log n`` with the 95 % confidence interval of the slope
``b +- t_{0.975, k-2} * SE(b)`` (``scipy.stats.linregress``), compared with ``b = -1/2``;
the size sweep gets the same fit against the number of neurons ``depth x width`` (the
quantity for which the paper's Theorem 3 states ``|V_NN - V| = O(1 / sqrt(n_NN))``).

    .venv/bin/python -m zubov_exp.studies.summarize_ablations [--metrics DIR] [--figures DIR]

(stage ``ablations_summary``).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

import numpy as np
from scipy import stats

from zubov_exp.analysis import alpha_for
from zubov_exp.paths import REPO_ROOT
from zubov_exp.plotting.style import new_figure, save
from zubov_exp.profile import figures_root, output_path

PAPER_M, PAPER_ALPHA, PAPER_DEPTH, PAPER_WIDTH = 250.0, 0.08, 16, 40
THEORY_SLOPE = -0.5

#: run-name patterns of the sweeps (``name:`` in conf/experiment/ablation_*.yaml)
PATTERNS = {
    "alpha": re.compile(r"^abl_alpha_(?P<alpha>[^_]+)$"),
    "M": re.compile(r"^abl_M_(?P<M>[^_]+)_alpha_(?P<alpha>[^_]+)$"),
    "size": re.compile(r"^abl_size_d(?P<depth>\d+)_w(?P<width>\d+)$"),
    "data": re.compile(r"^abl_data_n(?P<n>\d+)$"),
}

#: what each row keeps from the stage metrics
KEEP = {
    "evaluate": ["val_rmse", "val_rmse_inner", "val_rmse_outer", "val_max_abs", "val_p25",
                 "val_p75", "val_verdict_accuracy", "val_verdict_false_stable_rate",
                 "val_verdict_false_unstable_rate", "val_n"],
    "train": ["n_parameters", "best_val_loss", "epochs_run", "training_seconds"],
    "generate": ["train_n_traj", "train_size", "train_n_stable_traj", "val_n_traj", "val_size",
                 "train_seconds", "val_seconds"],
}


def _number(text: str):
    return None if text == "None" else float(text)


def read_rows(metrics_dir: Path) -> tuple[dict[str, list[dict]], list[str]]:
    """``{sweep: [row, ...]}`` and the names of incomplete members (skipped)."""
    rows: dict[str, list[dict]] = {k: [] for k in PATTERNS}
    incomplete = []
    for folder in sorted(Path(metrics_dir).glob("abl_*")):
        if not folder.is_dir():
            continue
        sweep, match = next(((s, m) for s, pat in PATTERNS.items() if (m := pat.match(folder.name))),
                            (None, None))
        if match is None:
            incomplete.append(folder.name)
            continue
        files = {stage: folder / f"{stage}.json" for stage in KEEP}
        if not all(f.exists() for f in files.values()):
            incomplete.append(folder.name)
            continue
        row = {"name": folder.name}
        for key, text in match.groupdict().items():
            row[key] = int(text) if key in ("depth", "width", "n") else _number(text)
        for stage, path in files.items():
            m = json.loads(path.read_text())
            row.update({k: m[k] for k in KEEP[stage] if k in m})
        if sweep == "M":
            row["alpha_rule"] = row["alpha"] is None
            row["alpha_value"] = alpha_for(row["M"], row["alpha"])
        rows[sweep].append(row)
    return rows, incomplete


def loglog_fit(n, rmse) -> dict:
    """OLS of ``log rmse`` on ``log n``; the slope's 95 % CI from its standard error."""
    x, y = np.log(np.asarray(n, float)), np.log(np.asarray(rmse, float))
    if len(x) < 3:
        raise ValueError(f"a slope with a confidence interval needs >= 3 points, got {len(x)}")
    fit = stats.linregress(x, y)
    dof = len(x) - 2
    t = float(stats.t.ppf(0.975, dof))
    lo, hi = fit.slope - t * fit.stderr, fit.slope + t * fit.stderr
    return {"slope": float(fit.slope), "intercept": float(fit.intercept),
            "slope_stderr": float(fit.stderr), "t_0975": t, "dof": dof,
            "slope_ci95": [float(lo), float(hi)], "r_squared": float(fit.rvalue ** 2),
            "n_points": int(len(x)), "theory_slope": THEORY_SLOPE,
            "theory_in_ci95": bool(lo <= THEORY_SLOPE <= hi)}


def _ticks_at(ax, values) -> None:
    """Log-x ticks at the swept values, plainly labelled."""
    from matplotlib.ticker import NullFormatter

    vals = sorted(set(values))
    ax.set_xticks(vals)
    ax.set_xticklabels([f"{v:g}" for v in vals])
    ax.xaxis.set_minor_formatter(NullFormatter())


def _verdict_panel(ax, x, rows, label_suffix=""):
    fs = [r["val_verdict_false_stable_rate"] for r in rows]
    fu = [r["val_verdict_false_unstable_rate"] for r in rows]
    ax.plot(x, fs, "o-", label=f"false-stable rate{label_suffix}")
    ax.plot(x, fu, "s--", label=f"false-unstable rate{label_suffix}")


def plot_alpha(rows, path):
    rows = sorted(rows, key=lambda r: r["alpha"])
    a = [r["alpha"] for r in rows]
    fig, (ax, ax2) = new_figure(ncols=2, figsize=(11.0, 4.4), layout="constrained")
    ax.plot(a, [r["val_rmse"] for r in rows], "o-", label="all validation points")
    if all("val_rmse_inner" in r for r in rows):
        ax.plot(a, [r["val_rmse_inner"] for r in rows], "^:", label="inner (V < 0.95)")
    ax.axvline(alpha_for(PAPER_M), color="0.4", ls="--", lw=1,
               label=f"alpha = 20/M = {alpha_for(PAPER_M):g}")
    ax.set(xscale="log", xlabel="alpha (M = 250)", ylabel="validation RMSE of V_NN",
           title="RMSE vs alpha")
    ax.legend(fontsize=9)
    _verdict_panel(ax2, a, rows)
    ax2.axvline(alpha_for(PAPER_M), color="0.4", ls="--", lw=1)
    ax2.set(xscale="log", xlabel="alpha (M = 250)", ylabel="rate (validation, level 0.99)",
            title="Verdict errors vs alpha")
    ax2.legend(fontsize=9)
    for a_ in (ax, ax2):
        _ticks_at(a_, a)
    return save(fig, path)


def plot_M(rows, path):
    fig, (ax, ax2) = new_figure(ncols=2, figsize=(11.0, 4.4), layout="constrained")
    for rule, marker, label in ((True, "o-", "alpha = 20 / M"), (False, "s--", "alpha fixed")):
        sel = sorted((r for r in rows if r["alpha_rule"] == rule), key=lambda r: r["M"])
        if not sel:
            continue
        if not rule:
            label = f"alpha = {sel[0]['alpha']:g} fixed"
        M = [r["M"] for r in sel]
        ax.plot(M, [r["val_rmse"] for r in sel], marker, label=label)
        ax2.plot(M, [r["val_verdict_false_stable_rate"] for r in sel], marker,
                 label=f"false-stable, {label}")
        ax2.plot(M, [r["val_verdict_false_unstable_rate"] for r in sel], marker, alpha=0.5,
                 label=f"false-unstable, {label}")
    for a in (ax, ax2):
        a.axvline(PAPER_M, color="0.4", ls=":", lw=1)
        a.set(xscale="log", xlabel="M (dotted: the paper's 250)")
        _ticks_at(a, [r["M"] for r in rows])
    ax.set(ylabel="validation RMSE of V_NN", title="RMSE vs M")
    ax2.set(ylabel="rate (validation, level 0.99)", title="Verdict errors vs M")
    ax.legend(fontsize=9)
    ax2.legend(fontsize=8)
    return save(fig, path)


def plot_size(rows, fit, path):
    depths = sorted({r["depth"] for r in rows})
    widths = sorted({r["width"] for r in rows})
    grid = np.full((len(depths), len(widths)), np.nan)
    for r in rows:
        grid[depths.index(r["depth"]), widths.index(r["width"])] = r["val_rmse"]
    fig, (ax, ax2) = new_figure(ncols=2, figsize=(11.5, 4.6), layout="constrained")
    ax.grid(False)
    lg = np.log10(grid)
    lo, hi = np.nanmin(lg), np.nanmax(lg)
    im = ax.imshow(lg, origin="lower", cmap="viridis_r", aspect="auto")
    for i in range(len(depths)):
        for j in range(len(widths)):
            if np.isfinite(grid[i, j]):
                paper = depths[i] == PAPER_DEPTH and widths[j] == PAPER_WIDTH
                dark = hi > lo and (lg[i, j] - lo) / (hi - lo) > 0.6  # dark cells: white text
                ax.text(j, i, f"{grid[i, j]:.3g}" + ("\n(paper)" if paper else ""), ha="center",
                        va="center", fontsize=8, color="white" if dark else "black",
                        fontweight="bold" if paper else "normal")
    ax.set(xticks=range(len(widths)), xticklabels=widths, yticks=range(len(depths)),
           yticklabels=depths, xlabel="width (neurons per hidden layer)",
           ylabel="depth (hidden layers)", title="Validation RMSE, depth x width")
    fig.colorbar(im, ax=ax, label="log10 RMSE")
    for k, d in enumerate(depths):
        sel = sorted((r for r in rows if r["depth"] == d), key=lambda r: r["width"])
        ax2.plot([d * r["width"] for r in sel], [r["val_rmse"] for r in sel], "o-",
                 color=f"C{k}", label=f"depth {d}")
    if fit is not None:
        xs = np.geomspace(min(r["neurons"] for r in rows), max(r["neurons"] for r in rows), 50)
        lo_, hi_ = fit["slope_ci95"]
        ax2.plot(xs, np.exp(fit["intercept"]) * xs ** fit["slope"], "k--", lw=1,
                 label=f"OLS, all: slope {fit['slope']:.2f} [{lo_:.2f}, {hi_:.2f}]")
    ax2.set(xscale="log", yscale="log", xlabel="neurons n_NN = depth x width",
            ylabel="validation RMSE", title="RMSE vs network size")
    # outside the axes: inside, it covered the two best (smallest-RMSE) points
    ax2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1), borderaxespad=0)
    return save(fig, path)


def plot_data(rows, fit, path):
    rows = sorted(rows, key=lambda r: r["n"])
    n = np.array([r["n"] for r in rows], float)
    e = np.array([r["val_rmse"] for r in rows], float)
    fig, ax = new_figure()
    ax.plot(n, e, "o", ms=7, label="validation RMSE")
    if fit is not None:
        xs = np.geomspace(n.min(), n.max(), 50)
        lo, hi = fit["slope_ci95"]
        ax.plot(xs, np.exp(fit["intercept"]) * xs ** fit["slope"], "-", color="C0",
                label=f"OLS fit: slope {fit['slope']:.3f}, 95 % CI [{lo:.3f}, {hi:.3f}]")
        x0, y0 = math.exp(np.mean(np.log(n))), math.exp(np.mean(np.log(e)))
        ax.plot(xs, y0 * (xs / x0) ** THEORY_SLOPE, "--", color="C3",
                label="slope -1/2, through the mean")
    ax.set(xscale="log", yscale="log", xlabel="training trajectories n",
           ylabel="validation RMSE of V_NN", title="RMSE vs training-set size (log-log)")
    _ticks_at(ax, n)
    ax.legend(fontsize=9)
    return save(fig, path)


def main(metrics_dir=None, figures_dir=None) -> dict:
    metrics_dir = Path(metrics_dir or REPO_ROOT / "paper_figures" / "metrics")
    figures_dir = Path(figures_dir or REPO_ROOT / "paper_figures")
    rows, incomplete = read_rows(metrics_dir)
    if not any(rows.values()):
        raise SystemExit(f"no ablation results under {metrics_dir}/abl_*: run the sweeps first "
                         "(experiments/ablations/README.md)")
    out: dict = {"incomplete": incomplete}
    plots = {"alpha": plot_alpha, "M": plot_M}
    for sweep, sweep_rows in rows.items():
        if not sweep_rows:
            print(f"warning: no complete members of the {sweep} sweep", file=sys.stderr)
            out[sweep] = {"rows": [], "missing": True}
            continue
        entry = {"rows": sweep_rows}
        path = figures_dir / f"ablation_{sweep}.png"
        if sweep == "data":
            good = [r for r in sweep_rows if r.get("val_rmse", 0) > 0]
            entry["fit"] = fit = loglog_fit([r["n"] for r in good],
                                            [r["val_rmse"] for r in good]) if len(good) >= 3 else None
            plot_data(sweep_rows, fit, path)
        elif sweep == "size":
            for r in sweep_rows:
                r["neurons"] = r["depth"] * r["width"]
            good = [r for r in sweep_rows if r.get("val_rmse", 0) > 0]
            entry["fit_neurons"] = fit = loglog_fit([r["neurons"] for r in good],
                                                    [r["val_rmse"] for r in good]) if len(good) >= 3 else None
            plot_size(sweep_rows, fit, path)
        else:
            plots[sweep](sweep_rows, path)
        entry["figure"] = path.name
        out[sweep] = entry
    metrics_dir.mkdir(parents=True, exist_ok=True)
    (metrics_dir / "ablations.json").write_text(json.dumps(out, indent=2, sort_keys=True) + "\n")
    for sweep in PATTERNS:
        for r in out[sweep]["rows"]:
            print(f"{r['name']:28s} RMSE {r['val_rmse']:.4g}  false-stable "
                  f"{r['val_verdict_false_stable_rate']:.3g}  epochs {r.get('epochs_run')}")
    fit = out["data"].get("fit")
    if fit:
        print(f"data size: slope {fit['slope']:.3f}, 95 % CI [{fit['slope_ci95'][0]:.3f}, "
              f"{fit['slope_ci95'][1]:.3f}] (theory -1/2 inside: {fit['theory_in_ci95']})")
    if incomplete:
        print(f"skipped (incomplete or unknown): {', '.join(incomplete)}", file=sys.stderr)
    return out


def cli(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--metrics", type=Path, default=figures_root() / "metrics",
                        help="folder with abl_*/ metrics (default paper_figures/metrics; the "
                             "small profile: outputs/small/paper_figures/metrics)")
    parser.add_argument("--figures", type=Path, default=figures_root(),
                        help="where the figures go (default paper_figures; the small profile: "
                             "outputs/small/paper_figures)")
    args = parser.parse_args(argv)
    return main(args.metrics, output_path(args.figures))


if __name__ == "__main__":
    cli()
