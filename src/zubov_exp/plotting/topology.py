"""One-line diagram of a grid (NE39: the paper's Fig. ``fig:NE-39``).

Drawn from the branch data of the grid's network (:class:`zubov_exp.systems.grid.GridNetwork`)
with networkx: a deterministic Kamada-Kawai layout (no random start), all buses labelled,
the generator buses as squares tagged ``G1``..``Gm`` (machines in the case's order),
transformer branches dashed. Node and label sizes shrink with the number of buses beyond 39.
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


def plot_grid_topology(system, path) -> Path:
    """Draw the network of ``system`` (a grid: NE39 or any SwingGrid) and save it as a PNG.

    Parameters
    ----------
    system : zubov_exp.systems.grid.SwingGrid
        Its ``network`` gives buses, branches and generator buses; its optional
        ``topology_labels`` (``title``, ``generators``) the title and the legend's
        generator entry.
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

    graph, lines, trafos = _graph(net)
    pos = _layout(graph)

    n = len(net.bus_ids)
    small = min(1.0, 39.0 / n)  # NE39's sizes up to 39 buses, smaller beyond
    gens, loads, plain = _bus_kinds(net)

    labels = dict(getattr(system, "topology_labels", None) or {})
    title = labels.get("title") or (
        f"{system.name}: {len(net.gen_buses)}-machine {n}-bus system ({len(net.branches)} "
        f"branches; {getattr(system, 'network_spec', '')})")
    gen_label = labels.get("generators") or "generator bus (Gk: machine k of the case)"

    fig, ax = plt.subplots(figsize=(11, 9) if n <= 60 else (16, 13))
    nx.draw_networkx_edges(graph, pos, edgelist=lines, ax=ax, width=1.6, edge_color="0.35")
    nx.draw_networkx_edges(graph, pos, edgelist=trafos, ax=ax, width=1.6, style="dashed",
                           edge_color="tab:orange")
    nx.draw_networkx_nodes(graph, pos, nodelist=plain, ax=ax, node_size=330 * small,
                           node_color="white", edgecolors="0.2")
    nx.draw_networkx_nodes(graph, pos, nodelist=loads, ax=ax, node_size=330 * small,
                           node_color="lightskyblue", edgecolors="0.2")
    nx.draw_networkx_nodes(graph, pos, nodelist=gens, ax=ax, node_size=520 * small, node_shape="s",
                           node_color="salmon", edgecolors="darkred", linewidths=1.5)
    nx.draw_networkx_labels(graph, pos, ax=ax, font_size=8 if n <= 39 else 6)
    _generator_tags(ax, pos, net.gen_buses, fontsize=10 if n <= 39 else 7)
    _legend(ax, gen_label)
    ax.set_title(title)
    ax.set_axis_off()
    ax.margins(0.08)
    fig.tight_layout()
    mark(fig)
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return path


def _graph(net) -> tuple[nx.Graph, list, list]:
    """The network's buses and branches as a graph, and its lines and transformers apart."""
    graph = nx.Graph()
    graph.add_nodes_from(int(b) for b in net.bus_ids)
    lines, trafos = [], []
    for (a, b), is_tr in zip(net.branches.tolist(), net.is_transformer.tolist()):
        graph.add_edge(a, b)
        (trafos if is_tr else lines).append((a, b))
    return graph, lines, trafos


def _bus_kinds(net) -> tuple[list, list, list]:
    """The generator buses (each once: a bus may hold two machines), the load buses without a
    generator, and the other buses."""
    gens = list(dict.fromkeys(int(b) for b in net.gen_buses))
    loads = [int(b) for b, s in zip(net.bus_ids, net.S_load) if abs(s) > 0 and int(b) not in gens]
    plain = [int(b) for b in net.bus_ids if int(b) not in gens and int(b) not in loads]
    return gens, loads, plain


def _generator_tags(ax, pos: dict, gen_buses, fontsize: float) -> None:
    """The "Gk" tags, pushed outward from the drawing's centre so they do not cover edges."""
    cx = sum(p[0] for p in pos.values()) / len(pos)
    cy = sum(p[1] for p in pos.values()) / len(pos)
    for k, b in enumerate((int(g) for g in gen_buses), start=1):
        x, y = pos[b]
        dx, dy = x - cx, y - cy
        norm = max((dx * dx + dy * dy) ** 0.5, 1e-9)
        ax.annotate(f"G{k}", (x, y), xytext=(x + 0.09 * dx / norm, y + 0.09 * dy / norm),
                    ha="center", va="center", fontsize=fontsize, fontweight="bold",
                    color="darkred")


def _legend(ax, gen_label: str) -> None:
    handles = [
        Line2D([], [], marker="s", ls="", ms=10, mfc="salmon", mec="darkred",
               label=gen_label),
        Line2D([], [], marker="o", ls="", ms=9, mfc="lightskyblue", mec="0.2", label="load bus"),
        Line2D([], [], marker="o", ls="", ms=9, mfc="white", mec="0.2", label="other bus"),
        Line2D([], [], color="0.35", lw=1.6, label="line"),
        Line2D([], [], color="tab:orange", lw=1.6, ls="--", label="transformer"),
    ]
    ax.legend(handles=handles, loc="lower left", fontsize=8, framealpha=0.9)


#: The name from when only NE39 had a diagram.
plot_ne39_topology = plot_grid_topology
