"""Figures of certificates: the certified set over the limit cycle and the V_NN level curves
(formal), the Clopper-Pearson bound against the level (statistical)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_formal(model, system, cert, path, n: int = 401, doa_grid: int = 201) -> Path:
    """The certified set, V_NN's level curves, the quadratic region and the DOA's boundary:
    the limit cycle where the system has one, else Algorithm 1's stable / unstable boundary on
    a ``doa_grid``-squared grid (stopping level: the model's M, else 200; 0: not drawn)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    box = model if hasattr(model, "region_low") else model.regressor  # a composite: its regressor's
    lo, hi = np.asarray(box.region_low), np.asarray(box.region_high)
    g1, g2 = np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n)
    X, Y = np.meshgrid(g1, g2)
    V = model(np.stack([X.ravel(), Y.ravel()], 1)).reshape(X.shape)
    fig, ax = plt.subplots(figsize=(6.2, 5.6))
    ax.contourf(X, Y, V <= cert.level, levels=[0.5, 1.5], colors=["#9ecae1"], alpha=0.8)
    cs = ax.contour(X, Y, V, levels=[0.2, 0.4, 0.6, 0.8, 0.9, 0.99], colors="0.35",
                    linewidths=0.7)
    ax.clabel(cs, fontsize=7, fmt="%.2f")
    ax.contour(X, Y, V, levels=[cert.level], colors="#08519c", linewidths=1.6)
    P, r = np.asarray(cert.quadratic_region["P"]), cert.quadratic_region["r"]
    w, U = np.linalg.eigh(P)
    t = np.linspace(0, 2 * np.pi, 400)
    ell = (np.stack([np.cos(t), np.sin(t)], 1) * np.sqrt(r / w)) @ U.T
    if cert.quadratic_region.get("center") is not None:  # around x_e (systems from equations)
        ell = ell + 0.5 * (np.asarray(cert.quadratic_region["center"][0])
                           + np.asarray(cert.quadratic_region["center"][1]))
    ax.plot(ell[:, 0], ell[:, 1], color="#31a354", lw=1.2, label="quadratic region")
    dom = getattr(cert, "domain", None)
    if dom:  # a composite: the box D of the regressor's proof (p > theta proven outside it)
        (a0, a1), (b0, b1) = dom["low"], dom["high"]
        ax.plot([a0, b0, b0, a0, a0], [a1, a1, b1, b1, a1], color="#e6550d", lw=1.0,
                label="D (classifier: unstable outside)")
    if hasattr(system, "limit_cycle"):
        lc = system.limit_cycle()
        lc = np.vstack([lc, lc[:1]])
        ax.plot(lc[:, 0], lc[:, 1], "k--", lw=1.3, label="limit cycle (DOA boundary)")
    elif doa_grid:
        from zubov_exp.solvers import zubov_values

        M = getattr(getattr(model, "regressor", model), "M", None) or 200.0
        a1, a2 = np.linspace(lo[0], hi[0], doa_grid), np.linspace(lo[1], hi[1], doa_grid)
        A1, A2 = np.meshgrid(a1, a2)
        st = np.asarray(zubov_values(system, np.stack([A1.ravel(), A2.ravel()], 1), M=M).V) < 1
        ax.contour(A1, A2, st.reshape(A1.shape).astype(float), levels=[0.5], colors="k",
                   linestyles="--", linewidths=1.3)
        ax.plot([], [], "k--", lw=1.3, label=f"DOA boundary (Algorithm 1, {doa_grid}^2 grid)")
    frac = cert.certified_fraction_of_doa
    ax.set_title(f"certified {{V_NN <= {cert.level:.4f}}}: "
                 f"{'' if frac is None else f'{frac:.1%} of the DOA, '}{cert.n_boxes:,} boxes",
                 fontsize=10)
    names = getattr(system, "state_names", ["x1", "x2"])
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_statistical(cert, path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from zubov_exp.certify.statistical import cp_upper

    v, u = cert.samples["v_nn"], cert.samples["unstable"]
    order = np.argsort(v, kind="stable")
    v, u = v[order], u[order]
    m = np.arange(1, v.size + 1)
    b = cp_upper(np.cumsum(u), m, cert.confidence)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(v, b, lw=1.2, label=f"{cert.confidence:.0%} Clopper-Pearson upper bound")
    ax.plot(v, np.cumsum(u) / m, lw=0.9, color="0.5", label="unstable fraction below c")
    ax.axhline(cert.epsilon, color="r", ls=":", label=f"epsilon = {cert.epsilon:g}")
    if cert.level is not None:
        ax.axvline(cert.level, color="k", ls="--", lw=1,
                   label=f"c = {cert.level:.4f} ({cert.fraction_of_stable:.1%} of stable samples)")
    ax.set_yscale("log")
    ax.set_ylim(1e-4, 1.0)
    ax.set_xlabel("level c")
    ax.set_ylabel("P(unstable | V_NN <= c)")
    ax.set_title(f"statistical certificate, n = {cert.n:,} fresh samples", fontsize=10)
    ax.legend(fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return path
