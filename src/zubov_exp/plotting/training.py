"""Figures of Algorithm 2: training data, the network, learning curves, the error of V_NN.

Arrays (or the ``history`` dict of :func:`zubov_exp.models.train.train_model`) in, PNG out.
"""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection

from zubov_exp.plotting.style import new_figure, save


def _finite_1d(a, what: str) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64).reshape(-1)
    if arr.size == 0:
        raise ValueError(f"{what} is empty: nothing to plot")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} has {int((~np.isfinite(arr)).sum())} non-finite entries")
    return arr


def plot_error_hist_box(err, path, *, title: str = "Pointwise error on the validation set",
                        xlabel: str = "V_NN(x) - V(x)", bins: int = 80):
    """Paper Fig. "histogram and boxplot": the pointwise error, histogram over boxplot.

    Both panels show the central range ``[-R, R]``, ``R`` = the largest absolute 0.5 % /
    99.5 % quantile, so that the bell is visible; the text box gives RMSE, p25, p75 and the
    maximum ``|error|`` and how many points fall outside the drawn range.
    """
    e = _finite_1d(err, "err")
    q_lo, p25, med, p75, q_hi = np.percentile(e, [0.5, 25, 50, 75, 99.5])
    R = max(abs(q_lo), abs(q_hi), abs(p25), abs(p75), 1e-12) * 1.05
    fig, (ax, axb) = new_figure(nrows=2, sharex=True, figsize=(7.0, 5.6),
                                gridspec_kw={"height_ratios": [3.2, 1.0], "hspace": 0.08})
    counts, _, _ = ax.hist(e, bins=np.linspace(-R, R, bins + 1), color="C0", alpha=0.8)
    ax.axvline(p25, color="C1", ls="--", lw=1.2, label="p25, p75")
    ax.axvline(p75, color="C1", ls="--", lw=1.2)
    ax.set_ylim(0, 1.45 * max(counts.max(), 1))
    ax.legend(loc="upper right", fontsize=9)
    outside = int(np.sum(np.abs(e) > R))
    rmse = float(np.sqrt(np.mean(e * e)))
    imax = int(np.argmax(np.abs(e)))
    text = (f"n = {e.size}\nRMSE = {rmse:.3g}\np25 = {p25:.3g}, p75 = {p75:.3g}\n"
            f"max |err| = {abs(e[imax]):.3g} (at {e[imax]:+.3g})\n"
            f"{outside} points outside the drawn range")
    ax.text(0.02, 0.96, text, transform=ax.transAxes, va="top", ha="left", fontsize=9,
            bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.85, "edgecolor": "0.7"})
    ax.set(ylabel="count", title=title)
    axb.boxplot(e, orientation="horizontal", widths=0.6, whis=1.5, showfliers=True,
                flierprops={"marker": ".", "markersize": 2, "alpha": 0.4})
    axb.set(xlabel=xlabel, yticks=[], xlim=(-R, R))
    return save(fig, path)


def plot_learning_curves(history: dict, path, *, title: str = "Learning curves"):
    """Train and validation loss per epoch (log scale); L-BFGS steps, if any, after them."""
    ep = np.asarray(history.get("epoch", []), dtype=float)
    if ep.size == 0:
        raise ValueError("history['epoch'] is empty: nothing to plot")
    fig, ax = new_figure(figsize=(7.2, 4.6))
    curves = (("train_loss", "C0", "train loss"), ("val_loss", "C1", "val loss (MSE)"))
    for key, color, name in curves:
        y = np.asarray(history.get(key, []), dtype=float)
        if y.size == ep.size:
            ax.semilogy(ep, y, color=color, lw=1.6, label=name)
    if "initial_val_loss" in history:
        ax.semilogy([0], [history["initial_val_loss"]], "o", color="C1", ms=5,
                    label="val loss before training")
    steps = np.asarray(history.get("lbfgs_step", []), dtype=float)
    if steps.size:
        xs = ep[-1] + steps
        ax.axvspan(ep[-1], xs[-1], color="0.85", alpha=0.6, label="L-BFGS steps (1 per unit)")
        ax.semilogy(xs, history["lbfgs_train_loss"], color="C0", ls="--", lw=1.4)
        ax.semilogy(xs, history["lbfgs_val_loss"], color="C1", ls="--", lw=1.4)
    if "best_val_loss" in history:
        ax.axhline(history["best_val_loss"], color="C2", ls=":", lw=1.2,
                   label=f"best val loss {history['best_val_loss']:.3g}")
    ax.set(xlabel="epoch", ylabel="loss", title=title)
    ax.legend(loc="upper right", fontsize=9)
    return save(fig, path)


def _layer_nodes(n: int, max_drawn: int) -> tuple[np.ndarray, list[int], float | None]:
    """y positions of the drawn nodes of a layer of ``n``, their 1-based numbers, and the
    y of the ellipsis (None if every node is drawn)."""
    if n <= max_drawn:
        slots = np.arange(n, dtype=float)
        return (slots - slots.mean())[::-1], list(range(1, n + 1)), None
    top = max_drawn // 2
    bottom = max_drawn - top
    slots = np.arange(max_drawn + 1, dtype=float)
    y = (slots - slots.mean())[::-1]
    ys = np.concatenate([y[:top], y[top + 1:]])
    nums = list(range(1, top + 1)) + list(range(n - bottom + 1, n + 1))
    return ys, nums, float(y[top])


def plot_network_diagram(depth: int, width: int, in_dim: int, path, *, max_drawn: int = 8,
                         activation: str = "tanh", output: str = "linear"):
    """Paper Fig. "feedforward neural network": layered node-link drawing of the MLP.

    A layer with more than ``max_drawn`` neurons shows its first and last ones around a
    vertical ellipsis.
    """
    checks = (("depth", depth), ("width", width), ("in_dim", in_dim), ("max_drawn", max_drawn))
    for name, v in checks:
        if int(v) < 1:
            raise ValueError(f"plot_network_diagram: {name} must be >= 1, got {v!r}")
    sizes = [in_dim] + [width] * depth + [1]
    dx = 1.0
    fig, ax = new_figure(figsize=(max(6.0, 0.62 * len(sizes) + 2.2), 5.2))
    ax.grid(False)
    layers = [_layer_nodes(n, max_drawn) for n in sizes]
    segs = []
    for k in range(len(sizes) - 1):
        for y0 in layers[k][0]:
            for y1 in layers[k + 1][0]:
                segs.append([(k * dx, y0), ((k + 1) * dx, y1)])
    ax.add_collection(LineCollection(segs, colors="0.55", linewidths=0.35, alpha=0.5, zorder=1))
    colors = ["C2"] + ["C0"] * depth + ["C3"]
    ymax = max(np.max(np.abs(ly[0])) for ly in layers)
    for k, (ys, nums, yell) in enumerate(layers):
        ax.scatter(np.full(ys.size, k * dx), ys, s=55, color=colors[k], edgecolor="k",
                   linewidth=0.6, zorder=3)
        if yell is not None:
            ax.text(k * dx, yell, "\u22ee", ha="center", va="center", fontsize=14, zorder=3)
        if k == 0:
            for y, i in zip(ys, nums):
                ax.text(-0.18, y, f"$x_{{{i}}}$", ha="right", va="center", fontsize=9)
        elif k <= depth:
            ax.text(k * dx, ymax + 0.9, str(k), ha="center", va="bottom", fontsize=8, color="C0")
    ax.text(len(sizes) * dx - 1 + 0.2, 0.0, "$V_{NN}(x)$", ha="left", va="center", fontsize=11)
    ax.text(0, -ymax - 1.1, f"input\n{in_dim} states", ha="center", va="top", fontsize=9)
    ax.text((depth + 1) * dx, -ymax - 1.1, f"output\n1 {output}", ha="center", va="top",
            fontsize=9)
    mid = (1 + depth) / 2 * dx
    ax.annotate("", xy=(1 * dx - 0.2, -ymax - 0.7), xytext=(depth * dx + 0.2, -ymax - 0.7),
                arrowprops={"arrowstyle": "|-|", "color": "C0", "lw": 1.0})
    ax.text(mid, -ymax - 1.1, f"{depth} hidden layers \u00d7 {width} {activation}", ha="center",
            va="top", fontsize=11, color="C0")
    ax.text(mid, ymax + 1.5, "hidden layer", ha="center", va="bottom", fontsize=9, color="C0")
    ax.set_xlim(-1.0, len(sizes) * dx + 0.6)
    ax.set_ylim(-ymax - 2.4, ymax + 2.4)
    ax.axis("off")
    ax.set_title(f"Feedforward network: {in_dim} inputs, {depth} \u00d7 {width} {activation}, "
                 f"{output} output")
    return save(fig, path)


def plot_V_histogram(V, path, *, bins: int = 50,
                     title: str = "Histogram of V over the training data"):
    """Paper Fig. "histogram of V": V of the training points; ``V = 1`` exactly (outside
    the DOA or not settled within ``M``) is drawn as a separate bar to the right of 1."""
    v = _finite_1d(V, "V")
    if v.min() < 0 or v.max() > 1:
        raise ValueError(f"V must lie in [0, 1], got range [{v.min():.3g}, {v.max():.3g}]")
    one = v >= 1.0
    fig, ax = new_figure(figsize=(7.0, 4.6))
    edges = np.linspace(0.0, 1.0, bins + 1)
    ax.hist(v[~one], bins=edges, color="C0", alpha=0.85, label=f"0 <= V < 1 ({int((~one).sum())})")
    w = edges[1] - edges[0]
    ax.bar([1.0 + 1.5 * w], [int(one.sum())], width=w, color="C3", alpha=0.85,
           label=f"V = 1 ({int(one.sum())}, {100 * one.mean():.1f} %)")
    ax.set(xlabel="V(x)", ylabel="count", title=title, xlim=(0, 1.0 + 3 * w))
    ax.legend(loc="upper left", fontsize=9)
    return save(fig, path)
