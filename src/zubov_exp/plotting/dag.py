"""Layered DAGs of the swing equations and of ``W(x) = f(x)^T f(x) / 1000`` as compositional
functions (Kang, Sun & Xu, Section 5.3, Figs. ``fig_Pei`` and ``fig_z``; Kang & Gong).

The graphs are not drawn by hand: each function is first written as an expression tree
(:class:`Expr`: inputs, affine combinations, unary nonlinear functions) that follows the
equation term by term, and :func:`to_graph` turns the tree into a ``networkx.DiGraph``. A
node's ``layer`` is the length of the longest path from an input to it. With numeric
coefficients (the parameters of an NE39 system) the graph *is* the function:
:func:`evaluate` computes it node by node, and the tests compare that with the model's ``f``
and ``W``.

Swing equation of machine ``i`` (paper eq. ``eq_powersystem``)::

    dw_i/dt = w0/(2 H_i) (P_m - D (w_i - w0)/w0 - E_i^2 G_ii
                          - sum_{j != i} E_i E_j [B_ij sin(d_i - d_j) + G_ij cos(d_i - d_j)])

layer 0: inputs ``d_1..d_m, w_i``; layer 1: linear ``d_i - d_j`` (``j != i``); layer 2:
nonlinear ``sin``, ``cos``; layer 3: the linear output ``dw_i/dt`` (the constants ``P_m``,
``E_i^2 G_ii`` and ``D`` enter as its offset). The augmented equation
``dz/dt = f^T f / 1000``: inputs ``f_1..f_2m``, nonlinear ``(.)^2`` per component, linear
``sum / 1000``.

Compositional features (nonlinear nodes only): ``|V|`` the number of nonlinear nodes,
``r_max`` the largest input dimension of one, ``L_max`` the largest Lipschitz constant of the
function with respect to one (here: the absolute coefficient of the node in the linear output
it feeds). The paper: ``2(m - 1)`` nonlinear nodes per machine, ``2m`` for ``W``, so
``|V| = 2 m^2`` for the augmented system, and ``r_max = 1``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import networkx as nx
import numpy as np

from zubov_exp.plotting.style import DPI, new_figure, save

#: numpy implementations of the nonlinear node functions
FUNCTIONS = {"sin": np.sin, "cos": np.cos, "square": np.square}

NONLINEAR_COLOUR = "#f6b26b"
INPUT_COLOUR = "#dbe8f5"
LINEAR_COLOUR = "white"


# --------------------------------------------------------------------------------------------
# expression trees
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Expr:
    """A node of an expression tree.

    ``kind`` is ``input`` (a variable), ``linear`` (``const + sum_k coefs[k] * args[k]``;
    ``coefs``/``const`` may be ``None`` when only the structure is wanted) or ``nonlinear``
    (``FUNCTIONS[fn](args[0])``). ``key`` names the node in the graph; equal keys are one node.
    """

    key: str
    label: str
    kind: str
    args: tuple = ()
    coefs: Optional[tuple] = None
    const: Optional[float] = None
    fn: Optional[str] = None

    def __post_init__(self) -> None:
        if self.kind not in ("input", "linear", "nonlinear"):
            raise ValueError(f"Expr.kind must be input, linear or nonlinear, got {self.kind!r}")
        if self.kind == "nonlinear" and self.fn not in FUNCTIONS:
            raise ValueError(f"unknown nonlinear function {self.fn!r}; known: {sorted(FUNCTIONS)}")
        if self.coefs is not None and len(self.coefs) != len(self.args):
            raise ValueError(f"{self.key}: {len(self.coefs)} coefficients for {len(self.args)} inputs")


def var(key: str, label: str) -> Expr:
    return Expr(key, label, "input")


def lin(key: str, label: str, terms: list[tuple[Optional[float], Expr]],
        const: Optional[float] = None) -> Expr:
    coefs = tuple(c for c, _ in terms)
    return Expr(key, label, "linear", tuple(e for _, e in terms),
                None if any(c is None for c in coefs) else coefs, const)


def unary(key: str, label: str, fn: str, arg: Expr) -> Expr:
    return Expr(key, label, "nonlinear", (arg,), fn=fn)


def to_graph(roots: list[Expr], inputs: list[Expr] = ()) -> nx.DiGraph:
    """The DAG of the expression trees ``roots``: one node per distinct ``key``, an edge
    ``argument -> node`` carrying the coefficient (``coef``) for linear nodes.

    ``inputs`` fixes the order of the input nodes (it is the drawing order of layer 0); the
    other nodes are added in depth-first order of the trees. Node attributes: ``label``,
    ``kind``, ``nonlinear``, ``layer`` (longest path from an input), ``fn``, ``const``,
    ``input_dim`` (number of arguments) and ``output`` (whether it is one of ``roots``).
    """
    g = nx.DiGraph()

    def add(e: Expr) -> int:
        if e.key in g:
            if g.nodes[e.key]["kind"] != e.kind:
                raise ValueError(f"node {e.key!r} defined twice with different kinds")
            return g.nodes[e.key]["layer"]
        layers = [add(a) for a in e.args]
        layer = 0 if e.kind == "input" else 1 + max(layers)
        g.add_node(e.key, label=e.label, kind=e.kind, nonlinear=e.kind == "nonlinear",
                   layer=layer, fn=e.fn, const=e.const, input_dim=len(e.args), output=False)
        for k, a in enumerate(e.args):
            g.add_edge(a.key, e.key, coef=None if e.coefs is None else float(e.coefs[k]))
        return layer

    for e in inputs:
        add(e)
    for r in roots:
        add(r)
        g.nodes[r.key]["output"] = True
    _set_lipschitz(g)
    return g


def _set_lipschitz(g: nx.DiGraph) -> None:
    """``lipschitz`` of a nonlinear node: the sum over paths to an output through linear
    nodes of the product of ``|coef|`` (exact when every path is linear); ``None`` when a
    coefficient is unknown or a path passes another nonlinear node."""
    for n in g.nodes:
        g.nodes[n]["lipschitz"] = None
    for n, d in g.nodes(data=True):
        if not d["nonlinear"]:
            continue
        d["lipschitz"] = _linear_gain(g, n)


def _linear_gain(g: nx.DiGraph, n) -> Optional[float]:
    if g.nodes[n]["output"]:
        return 1.0
    total = 0.0
    for s in g.successors(n):
        c = g.edges[n, s]["coef"]
        if c is None or g.nodes[s]["nonlinear"]:
            return None
        rest = _linear_gain(g, s)
        if rest is None:
            return None
        total += abs(c) * rest
    return total


def evaluate(g: nx.DiGraph, values: dict[Any, np.ndarray]) -> dict[Any, np.ndarray]:
    """Compute every node of ``g`` from the input values (``{input key: array}``); needs the
    numeric coefficients. Returns ``{node: array}``."""
    out = {}
    for n in nx.topological_sort(g):
        d = g.nodes[n]
        if d["kind"] == "input":
            if n not in values:
                raise KeyError(f"no value for input {n!r}")
            out[n] = np.asarray(values[n], dtype=float)
        elif d["kind"] == "nonlinear":
            (a,) = g.predecessors(n)
            out[n] = FUNCTIONS[d["fn"]](out[a])
        else:
            acc = 0.0 if d["const"] is None else d["const"]
            for a in g.predecessors(n):
                c = g.edges[a, n]["coef"]
                if c is None:
                    raise ValueError(f"linear node {n!r} has no numeric coefficients: build the "
                                     "graph with parameters to evaluate it")
                acc = acc + c * out[a]
            out[n] = acc
    return out


# --------------------------------------------------------------------------------------------
# the paper's functions
# --------------------------------------------------------------------------------------------
def _check_m_i(m: int, i: int) -> None:
    if isinstance(m, bool) or not isinstance(m, int) or m < 2:
        raise ValueError(f"m (number of machines) must be an integer >= 2, got {m!r}")
    if isinstance(i, bool) or not isinstance(i, int) or not 1 <= i <= m:
        raise ValueError(f"machine i must be an integer in 1..{m}, got {i!r}")


def dag_coefficients(system) -> dict[str, np.ndarray]:
    """``E, H, G, B, D, Pm, omega0`` of a power system, the numbers a DAG's nodes show (not
    :func:`zubov_exp.systems.grid.swing_params`, the right-hand side's own coefficients)."""
    return {k: np.asarray(getattr(system, k), dtype=float)
            for k in ("E", "H", "G", "B", "D", "Pm", "omega0")}


def _delta(j: int) -> Expr:
    return var(f"delta_{j}", rf"$\delta_{{{j}}}$")


def _omega(i: int) -> Expr:
    return var(f"omega_{i}", rf"$\omega_{{{i}}}$")


def swing_expr(m: int, i: int, params: Optional[dict] = None, prefix: str = "") -> Expr:
    """Expression tree of ``dw_i/dt`` (paper eq. ``eq_powersystem``), machine ``i`` of ``m``
    (1-based). With ``params`` (see :func:`dag_coefficients`) the coefficients are numeric."""
    _check_m_i(m, i)
    p = params
    ii = i - 1
    if p is not None:
        c = p["omega0"] / (2.0 * p["H"][ii])
        E, G, B = p["E"], p["G"], p["B"]
        D = np.broadcast_to(p["D"], (m,))[ii]
    terms = []
    for j in range(1, m + 1):
        if j == i:
            continue
        jj = j - 1
        diff = lin(f"{prefix}d_{i}_{j}", rf"$\delta_{{{i}}}-\delta_{{{j}}}$",
                   [(1.0, _delta(i)), (-1.0, _delta(j))])
        s = unary(f"{prefix}sin_{i}_{j}", "sin", "sin", diff)
        k = unary(f"{prefix}cos_{i}_{j}", "cos", "cos", diff)
        if p is None:
            terms += [(None, s), (None, k)]
        else:
            terms += [(-c * E[ii] * E[jj] * B[ii, jj], s), (-c * E[ii] * E[jj] * G[ii, jj], k)]
    # -D (w_i - w0) / w0 = -(D / w0) w_i + D
    if p is None:
        terms.append((None, _omega(i)))
        const = None
    else:
        terms.append((-c * D / p["omega0"], _omega(i)))
        const = c * (p["Pm"][ii] - E[ii] ** 2 * G[ii, ii] + D)
    return lin(f"{prefix}f_{2 * i - 1}", rf"$d\omega_{{{i}}}/dt$", terms, const)


def swing_dag(m: int = 10, i: int = 1, params: Optional[dict] = None) -> nx.DiGraph:
    """Layered DAG of ``dw_i/dt`` of the swing equations (paper Fig. ``fig_Pei``).

    Node attributes ``layer`` (0 inputs, 1 ``d_i - d_j``, 2 ``sin``/``cos``, 3 output) and
    ``nonlinear``; with ``params`` also numeric edge ``coef`` and node ``lipschitz``.
    """
    root = swing_expr(m, i, params)
    inputs = [_delta(j) for j in range(1, m + 1)] + [_omega(i)]
    return to_graph([root], inputs)


def _f_labels(m: int) -> list[str]:
    # x = [w_1, d_1, ..., w_m, d_m] (paper's order): f_{2i-1} = dw_i/dt, f_{2i} = dd_i/dt
    return [rf"$f_{{{k}}}$" for k in range(1, 2 * m + 1)]


def augmented_expr(m: int, f_nodes: Optional[list[Expr]] = None) -> Expr:
    """Expression tree of ``dz/dt = W(x) = f(x)^T f(x) / 1000`` on the components of ``f``
    (inputs ``f_1..f_2m`` unless ``f_nodes`` gives their expressions)."""
    if isinstance(m, bool) or not isinstance(m, int) or m < 1:
        raise ValueError(f"m (number of machines) must be an integer >= 1, got {m!r}")
    if f_nodes is None:
        f_nodes = [var(f"f_{k}", lab) for k, lab in enumerate(_f_labels(m), start=1)]
    if len(f_nodes) != 2 * m:
        raise ValueError(f"need {2 * m} components of f, got {len(f_nodes)}")
    squares = [unary(f"sq_{k}", r"$(\cdot)^2$", "square", f) for k, f in enumerate(f_nodes, 1)]
    return lin("dz", r"$dz/dt$", [(1.0e-3, s) for s in squares])


def augmented_dag(m: int = 10) -> nx.DiGraph:
    """Layered DAG of ``dz/dt = f^T f / 1000`` (paper Fig. ``fig_z``): layer 0 the components
    ``f_1..f_2m`` of ``f`` (outputs of the f DAGs; attribute ``collapsed = "f(x)"``), layer 1
    the nonlinear ``(.)^2``, layer 2 the linear ``sum / 1000``."""
    inputs = [var(f"f_{k}", lab) for k, lab in enumerate(_f_labels(m), start=1)]
    g = to_graph([augmented_expr(m, inputs)], inputs)
    for n in inputs:
        g.nodes[n.key]["collapsed"] = "f(x)"
    return g


def augmented_system_dag(m: int = 10, params: Optional[dict] = None) -> nx.DiGraph:
    """One DAG of ``W`` as a function of the state: the ``m`` swing DAGs (their nodes kept
    apart per machine, as the paper counts them), ``f_{2i} = w_i - w0``, and ``sum f_k^2 /
    1000``. Its nonlinear nodes are those of the augmented system ``(f, W)``: ``2 m^2``."""
    fs = []
    for i in range(1, m + 1):
        fs.append(swing_expr(m, i, params, prefix=f"m{i}_"))
        w0 = None if params is None else -float(params["omega0"])
        fs.append(lin(f"m{i}_f_{2 * i}", rf"$d\delta_{{{i}}}/dt$", [(1.0, _omega(i))], w0))
    inputs = []
    for i in range(1, m + 1):
        inputs += [_omega(i), _delta(i)]
    return to_graph([augmented_expr(m, fs)], inputs)


def compositional_features(graph: nx.DiGraph) -> dict:
    """``|V|`` (``n_nonlinear``), ``r_max``, the number of layers, node/edge counts and
    ``L_max`` (``None`` unless every nonlinear node has a Lipschitz constant)."""
    nonlinear = [n for n, d in graph.nodes(data=True) if d.get("nonlinear")]
    dims = [graph.in_degree(n) for n in nonlinear]
    lips = [graph.nodes[n].get("lipschitz") for n in nonlinear]
    layers = {d["layer"] for _, d in graph.nodes(data=True)}
    return {
        "n_nonlinear": len(nonlinear),
        "r_max": max(dims) if dims else 0,
        "n_layers": len(layers),
        "n_nodes": graph.number_of_nodes(),
        "n_edges": graph.number_of_edges(),
        "L_max": max(lips) if lips and all(v is not None for v in lips) else None,
    }


# --------------------------------------------------------------------------------------------
# drawing
# --------------------------------------------------------------------------------------------
def layered_positions(graph: nx.DiGraph, gap: float = 1.0) -> dict:
    """Positions of a layered drawing, layers left to right.

    ``x``: networkx ``multipartite_layout`` by ``layer``, rescaled so that layer ``k`` lies
    at ``x = k``. ``y``: the widest layer in insertion order, ``gap`` apart; every other
    layer, outwards from it, at the barycentre of its neighbours in the adjacent placed layer
    (Sugiyama's heuristic), then pushed ``gap`` apart. A node joined to placed nodes only by
    edges that skip layers goes below the rest (its edges are drawn along the bottom); a hub,
    joined to more than two and at least half of the adjacent placed layer, goes above the rest
    (at its barycentre it would squeeze in between the nodes that belong there); inputs of a
    ``collapsed`` group keep their insertion order.
    """
    base = nx.multipartite_layout(graph, subset_key="layer", align="vertical")
    by_layer: dict[int, list] = {}
    for n, d in graph.nodes(data=True):
        by_layer.setdefault(d["layer"], []).append(n)
    xs = sorted({float(base[n][0]) for n in graph})
    x_of = {x: k for k, x in enumerate(xs)}  # multipartite x -> rank of the layer
    widest = max(by_layer, key=lambda k: (len(by_layer[k]), -k))
    y = {n: -t * gap for t, n in enumerate(by_layer[widest])}
    for k in sorted(by_layer, key=lambda k: (abs(k - widest), k))[1:]:
        wanted, below, above = {}, [], []
        placed_next = sum(1 for v in y if abs(graph.nodes[v]["layer"] - k) == 1)
        for n in by_layer[k]:
            nb = [v for v in nx.all_neighbors(graph, n) if v in y]
            near = [y[v] for v in nb if abs(graph.nodes[v]["layer"] - k) == 1]
            if graph.nodes[n].get("collapsed") or not nb:
                wanted[n] = None
            elif not near:
                below.append(n)
            elif len(near) > 2 and 2 * len(near) >= placed_next and len(by_layer[k]) > 2:
                above.append(n)
            else:
                wanted[n] = float(np.mean(near))
        if any(v is None for v in wanted.values()):  # insertion order from the top
            top = max(y.values())
            seq = list(wanted)
            ys = [top - t * gap for t in range(len(seq))]
        else:
            seq = sorted(wanted, key=lambda n: -wanted[n])
            ys = [wanted[n] for n in seq]
            for t in range(1, len(ys)):
                ys[t] = min(ys[t], ys[t - 1] - gap)
            if ys:  # re-centre on the barycentres
                shift = np.mean([wanted[n] for n in seq]) - np.mean(ys)
                ys = [v + shift for v in ys]
        y.update(zip(seq, ys))
        roof = max(y.values())
        for t, n in enumerate(above, start=1):
            y[n] = roof + t * gap
        floor = min(y.values())
        for t, n in enumerate(below, start=1):
            y[n] = floor - t * gap
    return {n: (float(x_of[float(base[n][0])]), float(y[n])) for n in graph}


def _colour(d: dict) -> str:
    if d["nonlinear"]:
        return NONLINEAR_COLOUR
    return INPUT_COLOUR if d["kind"] == "input" else LINEAR_COLOUR


LAYER_TITLES = {"input": "inputs", "linear": "linear", "nonlinear": "nonlinear"}


def plot_dag(graph: nx.DiGraph, path, title: str, *, note: Optional[str] = None,
             layer_titles: Optional[dict[int, str]] = None, figsize=None,
             fontsize: float = 10.0) -> Path:
    """Draw a layered DAG (layers left to right) and save it as a PNG.

    Nonlinear nodes are coloured, linear ones white, inputs light blue; every node is
    labelled; edges are arrows clipped at the label boxes. ``note`` is printed under the
    graph; ``layer_titles`` (``{layer: text}``) above each column (default: the node kinds
    in that layer); a group of ``collapsed`` inputs is framed and named.
    """
    pos = layered_positions(graph)
    layers = sorted({d["layer"] for _, d in graph.nodes(data=True)})
    ys = [p[1] for p in pos.values()]
    height = max(ys) - min(ys)
    if figsize is None:
        figsize = (2.3 * len(layers) + 1.5, max(4.0, 0.42 * height + 2.2))
    fig, ax = new_figure(figsize=figsize)
    ax.grid(False)
    ax.set_axis_off()
    texts = {}
    for n, d in graph.nodes(data=True):
        x, yv = pos[n]
        out = d.get("output")
        pad = 0.35 if not out else min(0.35 + 0.04 * graph.in_degree(n), 1.1)
        texts[n] = ax.text(x, yv, d["label"], ha="center", va="center", fontsize=fontsize,
                           zorder=3, bbox={"boxstyle": f"round,pad={pad:.2f}",
                                           "facecolor": _colour(d),
                                           "edgecolor": "0.2", "linewidth": 1.8 if out else 1.0})
    ax.set_xlim(min(layers) - 0.6, max(layers) + 0.6)
    ax.set_ylim(min(ys) - 0.9, max(ys) + 1.7)
    fig.set_dpi(DPI)  # the label boxes are clipped in display units: those of the saved file
    fig.canvas.draw()  # materialise the label boxes so that arrows can be clipped at them
    for a, b in graph.edges:
        skip = graph.nodes[b]["layer"] - graph.nodes[a]["layer"] > 1
        # an edge that skips layers runs along the bottom, then up into its target
        style = "angle,angleA=0,angleB=90,rad=6" if skip else "arc3"
        ax.annotate("", xy=pos[b], xytext=pos[a], zorder=4,  # after the boxes: clipped at them
                    arrowprops={"arrowstyle": "-|>", "color": "0.35", "lw": 0.8,
                                "mutation_scale": 10, "shrinkA": 0, "shrinkB": 0,
                                "connectionstyle": style,
                                "patchA": texts[a].get_bbox_patch(),
                                "patchB": texts[b].get_bbox_patch()})
    collapsed = [n for n, d in graph.nodes(data=True) if d.get("collapsed")]
    if collapsed:
        from matplotlib.patches import FancyBboxPatch

        cx = [pos[n][0] for n in collapsed]
        cy = [pos[n][1] for n in collapsed]
        ax.add_patch(FancyBboxPatch((min(cx) - 0.32, min(cy) - 0.55), 0.64 + max(cx) - min(cx),
                                    1.1 + max(cy) - min(cy), boxstyle="round,pad=0.02",
                                    facecolor="none", edgecolor="C0", lw=1.4, ls="--", zorder=1))
    for k in layers:
        if layer_titles and k in layer_titles:
            head = layer_titles[k]
        else:
            kinds = sorted({graph.nodes[n]["kind"] for n in graph if graph.nodes[n]["layer"] == k})
            head = " + ".join(LAYER_TITLES[s] for s in kinds)
        ax.text(k, max(ys) + 1.3, f"layer {k}\n{head}", ha="center", va="center",
                fontsize=fontsize - 1, color="0.25")
    feats = compositional_features(graph)
    sub = (f"|V| = {feats['n_nonlinear']} nonlinear nodes (coloured), r_max = {feats['r_max']}, "
           f"{feats['n_layers']} layers")
    if feats["L_max"] is not None:
        sub += f", largest Lipschitz constant of a node L_max = {feats['L_max']:.4g}"
    ax.set_title(f"{title}\n{sub}", fontsize=fontsize + 1)
    if note:
        ax.text(0.5, -0.01, note, transform=ax.transAxes, ha="center", va="top",
                fontsize=fontsize - 0.5)
    return save(fig, path)


SWING_NOTE = (r"$\frac{d\omega_i}{dt}=\frac{\omega_0}{2H_i}\left(P_m-D\frac{\omega_i-\omega_0}"
              r"{\omega_0}-E_i^2G_{ii}-\sum_{j\neq i}E_iE_j\left[B_{ij}\sin(\delta_i-\delta_j)"
              r"+G_{ij}\cos(\delta_i-\delta_j)\right]\right)$")
AUGMENTED_NOTE = (r"$\frac{dz}{dt}=W(x)=\frac{1}{1000}\,f(x)^\top f(x)$;  "
                  r"$f_{2i-1}=d\omega_i/dt$, $f_{2i}=d\delta_i/dt$ (framed: the outputs of the "
                  r"f DAGs)")


def write_dag_figures(figdir, m: int = 10, system=None, *, i: int = 1,
                      name: str = "ne39") -> dict:
    """Write ``<figdir>/<name>_dag_f.png`` (DAG of ``dw_i/dt``) and
    ``<figdir>/<name>_dag_augmented.png`` (DAG of ``dz/dt``); return the compositional
    features as a flat dict of numbers (for ``metrics/<name>/dags.json``).

    With ``system`` (an NE39 model with ``m`` machines) the edges carry its coefficients and
    ``L_max`` is reported; the totals come from :func:`augmented_system_dag`, the whole
    augmented vector field in one graph.
    """
    figdir = Path(figdir)
    params = dag_coefficients(system) if system is not None else None
    if params is not None and len(params["E"]) != m:
        raise ValueError(f"system has {len(params['E'])} machines, m = {m}")
    gf = swing_dag(m, i, params)
    gz = augmented_dag(m)
    gall = augmented_system_dag(m, params)
    ff, fz, fall = (compositional_features(g) for g in (gf, gz, gall))
    per_machine = [compositional_features(swing_dag(m, k, params)) for k in range(1, m + 1)]
    plot_dag(gf, figdir / f"{name}_dag_f.png",
             f"Layered DAG of $d\\omega_{{{i}}}/dt$ (swing equation, m = {m})",
             note=SWING_NOTE, layer_titles={0: "inputs", 1: r"linear $\delta_i-\delta_j$",
                                            2: "nonlinear sin, cos", 3: "linear (output)"})
    plot_dag(gz, figdir / f"{name}_dag_augmented.png",
             f"Layered DAG of $dz/dt = W(x)$ (m = {m})", note=AUGMENTED_NOTE,
             layer_titles={0: "inputs f(x)", 1: r"nonlinear $(\cdot)^2$",
                           2: r"linear $\Sigma/1000$"})
    out: dict[str, Any] = {"m": m, "machine": i}
    for tag, feats in (("f", ff), ("augmented", fz), ("total", fall)):
        out.update({f"{tag}_{k}": v for k, v in feats.items() if v is not None})
    out["f_n_nonlinear_all_machines"] = sum(p["n_nonlinear"] for p in per_machine)
    out["total_n_nonlinear_paper"] = 2 * m * m
    out["f_n_nonlinear_paper"] = 2 * (m - 1)
    out["augmented_n_nonlinear_paper"] = 2 * m
    if params is not None:
        out["f_L_max_all_machines"] = max(p["L_max"] for p in per_machine)
    return out
