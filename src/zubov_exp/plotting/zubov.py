"""Figures of Algorithm 1: tanh(z), the I-value plot, level curves of V. Arrays in, PNG out."""

from __future__ import annotations

import numpy as np

from zubov_exp.plotting.style import new_figure, save


def _labels(ax, cs, fmt):
    """Level labels cut into their lines, on a white box: readable on any line colour."""
    for text in ax.clabel(cs, fmt=fmt, fontsize=9, inline=True, inline_spacing=6):
        text.set_bbox(dict(facecolor="white", edgecolor="0.3", alpha=0.9, pad=1.5, lw=0.5))
        text.set_color("black")


def plot_tanh(path, z_max: float = 25.0):
    """Paper Fig. "tanh": V = tanh(z), with the boundary layer tanh(20) ~ 1 - 4e-18 marked."""
    fig, (ax, ax2) = new_figure(ncols=2, figsize=(10, 4))
    z = np.linspace(0, z_max, 1000)
    ax.plot(z, np.tanh(z), lw=2)
    ax.axvline(20, color="C3", ls="--", lw=1, label="z = 20 (boundary layer)")
    ax.set(xlabel="z", ylabel="tanh(z)", title="tanh(z)")
    ax.legend(loc="lower right")
    zz = np.linspace(0, z_max, 1000)
    # 1 - tanh(z) = 2 / (exp(2z) + 1), computed without cancellation
    ax2.semilogy(zz, 2.0 / (np.exp(2 * zz) + 1.0), lw=2)
    ax2.axvline(20, color="C3", ls="--", lw=1)
    ax2.axhline(np.finfo(float).eps, color="gray", ls=":", lw=1, label="float64 eps")
    ax2.set(xlabel="z", ylabel="1 - tanh(z)", title="distance to 1 (log scale)")
    ax2.legend(loc="upper right")
    return save(fig, path)


def plot_ivalues(I: np.ndarray, M: float, suggestion: dict, path, title: str):
    """Paper Fig. "I-value plot": I(x_i) per sample; samples with z > M drawn at I = M."""
    fig, ax = new_figure(figsize=(7.5, 4.8))
    I = np.asarray(I)
    idx = np.arange(I.size)
    conv = np.isfinite(I)
    ax.scatter(idx[conv], I[conv], s=4, color="C0", label=f"converged ({conv.sum()})")
    ax.scatter(idx[~conv], np.full((~conv).sum(), M), s=30, marker="$\\circledast$",
               color="C3", label=f"z > M, drawn at I = M ({(~conv).sum()})")
    lo, hi = suggestion["gap_low"], suggestion["gap_high"]
    if np.isfinite(lo):
        ax.axhspan(lo, hi, color="C2", alpha=0.12, label=f"gap ({lo:.3g}, {hi:.3g})")
    ax.axhline(suggestion["M"], color="C2", ls="--", lw=1.5,
               label=f"suggested M = {suggestion['M']:.3g} (alpha = 20/M)")
    ax.set(xlabel="sample index i", ylabel="I(x_i)", title=title, ylim=(0, M * 1.08))
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=9)
    return save(fig, path)


def plot_levelcurves(X1, X2, V, levels, path, *, boundary=None, title="", labels=("x1", "x2")):
    """Paper Fig. "Level curves": V(x) = r on a grid, with the true DOA boundary drawn over it."""
    fig, ax = new_figure(figsize=(6.4, 6.0))
    V = np.asarray(V).reshape(X1.shape)
    cf = ax.contourf(X1, X2, V, levels=np.linspace(0, 1, 21), cmap="viridis", alpha=0.55)
    fig.colorbar(cf, ax=ax, label="V(x)", shrink=0.85)
    cs = ax.contour(X1, X2, V, levels=sorted(levels), colors=["C1", "C0", "k"][: len(levels)],
                    linewidths=1.6)
    _labels(ax, cs, lambda r: f"V={r:g}")
    if boundary is not None:
        closed = np.vstack([boundary, boundary[:1]])
        ax.plot(closed[:, 0], closed[:, 1], color="C3", ls="--", lw=1.6,
                label="true DOA boundary (unstable limit cycle)")
        ax.legend(loc="lower left", fontsize=9)
    ax.set(xlabel=labels[0], ylabel=labels[1], title=title, aspect="equal")
    return save(fig, path)


def plot_levelcurves_pair(X1, X2, V, V_nn, levels, path, *, boundary=None, labels=("x1", "x2")):
    """Level curves of Algorithm 1's V (left) beside those of the network's V_NN (right)."""
    fig, axes = new_figure(ncols=2, figsize=(12, 5.6))
    closed = None if boundary is None else np.vstack([boundary, boundary[:1]])
    for ax, values, title in ((axes[0], V, "Algorithm 1: V(x) = r"), (axes[1], V_nn, "network: V_NN(x) = r")):
        values = np.asarray(values).reshape(X1.shape)
        ax.contourf(X1, X2, np.clip(values, 0, 1), levels=np.linspace(0, 1, 21), cmap="viridis", alpha=0.55)
        cs = ax.contour(X1, X2, values, levels=sorted(levels), colors=["C1", "C0", "k"][: len(levels)],
                        linewidths=1.6)
        _labels(ax, cs, lambda r: f"{r:g}")
        if closed is not None:
            ax.plot(closed[:, 0], closed[:, 1], color="C3", ls="--", lw=1.4, label="unstable limit cycle")
            ax.legend(loc="lower left", fontsize=9)
        ax.set(xlabel=labels[0], ylabel=labels[1], title=title, aspect="equal")
    return save(fig, path)
