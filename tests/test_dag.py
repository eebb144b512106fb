"""Layered DAGs of the swing equations and of W (paper Figs. fig_Pei, fig_z): the graphs have
the paper's compositional features, and with NE39's parameters they compute f and W."""

from __future__ import annotations

import json

import numpy as np
import pytest

from zubov_exp import load_system
from zubov_exp.plotting.dag import (
    augmented_dag,
    augmented_system_dag,
    compositional_features,
    dag_coefficients,
    evaluate,
    swing_dag,
    write_dag_figures,
)


@pytest.fixture(scope="module")
def ne39():
    return load_system("ne39")


def _layer(g, k):
    return [n for n, d in g.nodes(data=True) if d["layer"] == k]


@pytest.mark.parametrize("m", [3, 10])
def test_features_match_the_paper(m):
    per_machine = [compositional_features(swing_dag(m, i)) for i in range(1, m + 1)]
    for f in per_machine:
        assert f["n_nonlinear"] == 2 * (m - 1)  # "2(m - 1) nonlinear nodes" per i
        assert f["r_max"] == 1
        assert f["n_layers"] == 4
    z = compositional_features(augmented_dag(m))
    assert z["n_nonlinear"] == 2 * m  # "2m nonlinear nodes for the function in Fig. fig_z"
    assert z["r_max"] == 1 and z["n_layers"] == 3
    assert sum(f["n_nonlinear"] for f in per_machine) + z["n_nonlinear"] == 2 * m * m
    whole = compositional_features(augmented_system_dag(m))  # |V| = 2 m^2 from one graph
    assert whole["n_nonlinear"] == 2 * m * m
    assert whole["r_max"] == 1


@pytest.mark.parametrize("m,i", [(10, 1), (10, 7), (3, 2)])
def test_swing_dag_layers(m, i):
    g = swing_dag(m, i)
    inputs = set(_layer(g, 0))
    assert inputs == {f"delta_{j}" for j in range(1, m + 1)} | {f"omega_{i}"}
    diffs = _layer(g, 1)
    assert len(diffs) == m - 1 and not any(g.nodes[n]["nonlinear"] for n in diffs)
    for n in diffs:  # d_i - d_j reads exactly delta_i and delta_j
        j = int(n.rsplit("_", 1)[1])
        assert set(g.predecessors(n)) == {f"delta_{i}", f"delta_{j}"}
    trig = _layer(g, 2)
    assert all(g.nodes[n]["nonlinear"] for n in trig)
    assert sorted(g.nodes[n]["fn"] for n in trig) == ["cos"] * (m - 1) + ["sin"] * (m - 1)
    (out,) = _layer(g, 3)
    assert g.nodes[out]["output"] and not g.nodes[out]["nonlinear"]
    assert set(g.predecessors(out)) == set(trig) | {f"omega_{i}"}


def test_augmented_dag_layers():
    g = augmented_dag(10)
    assert len(_layer(g, 0)) == 20 and all(g.nodes[n]["collapsed"] == "f(x)" for n in _layer(g, 0))
    assert all(g.nodes[n]["fn"] == "square" for n in _layer(g, 1))
    assert _layer(g, 2) == ["dz"]


def _state_values(x):
    vals = {}
    for i in range(x.shape[1] // 2):
        vals[f"omega_{i + 1}"] = x[:, 2 * i]
        vals[f"delta_{i + 1}"] = x[:, 2 * i + 1]
    return vals


def test_graphs_compute_f_and_W(ne39):
    rng = np.random.default_rng(0)
    box = ne39.region
    x = box.low + (box.high - box.low) * rng.random((64, ne39.dim))
    F, W = ne39.f(x), ne39.W(x)
    p = dag_coefficients(ne39)
    vals = _state_values(x)
    for i in (1, 4, 10):
        g = swing_dag(10, i, p)
        got = evaluate(g, vals)[f"f_{2 * i - 1}"]
        np.testing.assert_allclose(got, F[:, 2 * i - 2], rtol=1e-10, atol=1e-9)
    gz = augmented_dag(10)
    got = evaluate(gz, {f"f_{k + 1}": F[:, k] for k in range(20)})["dz"]
    np.testing.assert_allclose(got, W, rtol=1e-12)
    whole = evaluate(augmented_system_dag(10, p), vals)["dz"]
    np.testing.assert_allclose(whole, W, rtol=1e-9)


def test_lipschitz_constants(ne39):
    p = dag_coefficients(ne39)
    g = swing_dag(10, 3, p)
    c = p["omega0"] / (2 * p["H"][2])
    # the paper's example: the cos node of d_i - d_1 has w0 / (2 H_i) E_i E_1 G_i1
    assert g.nodes["cos_3_1"]["lipschitz"] == pytest.approx(c * p["E"][2] * p["E"][0] * abs(p["G"][2, 0]))
    assert g.nodes["sin_3_1"]["lipschitz"] == pytest.approx(c * p["E"][2] * p["E"][0] * abs(p["B"][2, 0]))
    assert compositional_features(augmented_dag(10))["L_max"] == pytest.approx(1e-3)
    assert compositional_features(swing_dag(10, 3))["L_max"] is None  # no parameters


def test_bad_arguments():
    with pytest.raises(ValueError, match="machine i"):
        swing_dag(10, 11)
    with pytest.raises(ValueError, match="m"):
        swing_dag(1, 1)


def test_write_dag_figures(tmp_path, ne39):
    out = write_dag_figures(tmp_path, m=10, system=ne39)
    for name in ("ne39_dag_f.png", "ne39_dag_augmented.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    assert out["f_n_nonlinear"] == 18 and out["augmented_n_nonlinear"] == 20
    assert out["total_n_nonlinear"] == out["total_n_nonlinear_paper"] == 200
    assert out["total_r_max"] == 1
    assert out["f_L_max"] > 0 and out["augmented_L_max"] == pytest.approx(1e-3)
    json.dumps(out)  # a metrics file
    assert all(isinstance(v, (int, float)) for v in out.values())


def test_layout_puts_the_hub_above_and_the_rest_level_with_their_differences():
    """delta_1 feeds every difference node: at its barycentre it would sit among the other
    inputs and squeeze them; above them, each delta_j is level with its delta_1 - delta_j."""
    from zubov_exp.plotting.dag import layered_positions

    g = swing_dag(10, 1)
    pos = layered_positions(g)
    others = [f"delta_{j}" for j in range(2, 11)]
    assert pos["delta_1"][1] > max(pos[n][1] for n in others)
    diffs = {int(n.rsplit("_", 1)[1]): n for n in _layer(g, 1)}
    for j in range(2, 11):
        assert pos[f"delta_{j}"][1] == pytest.approx(pos[diffs[j]][1])
    ys = sorted(pos[n][1] for n in _layer(g, 0))
    assert min(np.diff(ys)) >= 1.0 - 1e-9  # nodes at least one gap apart
