"""One-line diagram of the New England 39-bus system (the paper's Fig. ``fig:NE-39``).

Drawn from the branch data of :class:`zubov_exp.systems.ne39.NE39Network` with networkx:
a deterministic Kamada-Kawai layout (no random start), all 39 buses labelled, the 10
generator buses as squares tagged ``G1``..``G10``, transformer branches dashed.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import networkx as nx  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from zubov_exp.plotting.style import mark  # noqa: E402


def _layout(graph: nx.Graph, min_dist: float = 0.09, rounds: int = 200) -> dict:
    """Kamada-Kawai positions (deterministic: from a fixed circular layout), then nodes closer
    than ``min_dist`` pushed apart (Kamada-Kawai puts buses 21 and 24 on top of each other)."""
    import numpy as np

    start = nx.circular_layout(sorted(graph.nodes))
    pos = nx.kamada_kawai_layout(graph, pos=start)
    nodes = sorted(pos)
    xy = np.array([pos[n] for n in nodes], dtype=float)
    for _ in range(rounds):
        d = xy[:, None, :] - xy[None, :, :]
        r = np.hypot(d[..., 0], d[..., 1]) + np.eye(len(xy))
        close = (r < min_dist) & ~np.eye(len(xy), dtype=bool)
        if not close.any():
            break
        push = np.where(close[..., None], d / r[..., None] * (min_dist - r[..., None]) / 2, 0.0)
        xy += push.sum(axis=1)
    return {n: xy[i] for i, n in enumerate(nodes)}


def plot_ne39_topology(system, path) -> Path:
    """Draw the 39-bus network of ``system`` (an ``NE39``) and save it as a PNG.

    Parameters
    ----------
    system : zubov_exp.systems.ne39.NE39
        Its ``network`` gives buses, branches and generator buses.
    path : str or Path
        Output file (PNG); parent folders are created.

    Returns
    -------
    Path
        The written file.
    """
    net = system.network
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)

    graph = nx.Graph()
    graph.add_nodes_from(int(b) for b in net.bus_ids)
    lines, trafos = [], []
    for (a, b), is_tr in zip(net.branches.tolist(), net.is_transformer.tolist()):
        graph.add_edge(a, b)
        (trafos if is_tr else lines).append((a, b))
    pos = _layout(graph)

    gens = [int(b) for b in net.gen_buses]
    loads = [int(b) for b, s in zip(net.bus_ids, net.S_load) if abs(s) > 0 and int(b) not in gens]
    plain = [int(b) for b in net.bus_ids if int(b) not in gens and int(b) not in loads]

    fig, ax = plt.subplots(figsize=(11, 9))
    nx.draw_networkx_edges(graph, pos, edgelist=lines, ax=ax, width=1.6, edge_color="0.35")
    nx.draw_networkx_edges(graph, pos, edgelist=trafos, ax=ax, width=1.6, style="dashed",
                           edge_color="tab:orange")
    nx.draw_networkx_nodes(graph, pos, nodelist=plain, ax=ax, node_size=330,
                           node_color="white", edgecolors="0.2")
    nx.draw_networkx_nodes(graph, pos, nodelist=loads, ax=ax, node_size=330,
                           node_color="lightskyblue", edgecolors="0.2")
    nx.draw_networkx_nodes(graph, pos, nodelist=gens, ax=ax, node_size=520, node_shape="s",
                           node_color="salmon", edgecolors="darkred", linewidths=1.5)
    nx.draw_networkx_labels(graph, pos, ax=ax, font_size=8)

    # "Gk" tags, pushed outward from the drawing's centre so they do not cover edges.
    cx = sum(p[0] for p in pos.values()) / len(pos)
    cy = sum(p[1] for p in pos.values()) / len(pos)
    for k, b in enumerate(gens, start=1):
        x, y = pos[b]
        dx, dy = x - cx, y - cy
        norm = max((dx * dx + dy * dy) ** 0.5, 1e-9)
        ax.annotate(f"G{k}", (x, y), xytext=(x + 0.09 * dx / norm, y + 0.09 * dy / norm),
                    ha="center", va="center", fontsize=10, fontweight="bold", color="darkred")

    handles = [
        Line2D([], [], marker="s", ls="", ms=10, mfc="salmon", mec="darkred",
               label="generator bus (G1-G9: buses 30-38, G10: New York equiv., bus 39)"),
        Line2D([], [], marker="o", ls="", ms=9, mfc="lightskyblue", mec="0.2", label="load bus"),
        Line2D([], [], marker="o", ls="", ms=9, mfc="white", mec="0.2", label="other bus"),
        Line2D([], [], color="0.35", lw=1.6, label="line"),
        Line2D([], [], color="tab:orange", lw=1.6, ls="--", label="transformer"),
    ]
    ax.legend(handles=handles, loc="lower left", fontsize=8, framealpha=0.9)
    ax.set_title(f"New England 10-machine 39-bus system ({len(net.branches)} branches; "
                 "pypower case39)")
    ax.set_axis_off()
    ax.margins(0.08)
    fig.tight_layout()
    mark(fig)
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path
