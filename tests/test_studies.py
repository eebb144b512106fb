"""zubov_exp.studies: the shared scoring, the data-set lookup and the headline table."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from zubov_exp.studies import common, headline


def test_roc_auc_against_counting_pairs():
    rng = np.random.default_rng(0)
    pos, neg = rng.normal(1.0, 1.0, 300).round(1), rng.normal(0.0, 1.0, 400).round(1)  # with ties
    pairs = (pos[:, None] > neg[None, :]).mean() + 0.5 * (pos[:, None] == neg[None, :]).mean()
    assert common.roc_auc(pos, neg) == pytest.approx(pairs, abs=1e-12)
    assert common.roc_auc(np.array([3.0, 4.0]), np.array([1.0, 2.0])) == 1.0
    assert common.roc_auc(np.array([1.0, 2.0]), np.array([3.0, 4.0])) == 0.0


def test_scores_at_a_false_unstable_target():
    p = np.array([0.9, 0.6, 0.35, 0.1, 0.05, 0.7, 0.2, 0.3])
    unstable = np.array([True, True, True, True, False, False, False, False])
    s = common.scores(p, unstable, 0.25)  # one of the four stable above the threshold
    assert s["false_stable_at_0.5"] == 0.5 and s["false_unstable_at_0.5"] == 0.25
    assert s["false_stable_at_target"] == 0.5  # theta = 0.4 (the 75th percentile of the stable): 0.35 and 0.1 missed


def _args(tmp_path):
    return argparse.Namespace(figures=tmp_path / "figs", outputs=tmp_path / "out", model=tmp_path / "m")


def test_load_sets_regenerates_a_missing_set_and_names_it_if_still_missing(tmp_path, monkeypatch):
    args = _args(tmp_path)
    gen = args.figures / "metrics" / "ne39" / "generate.json"
    gen.parent.mkdir(parents=True)
    gen.write_text(json.dumps({"val_file": "ne39-val-abc.npz"}))
    calls = []
    monkeypatch.setattr(common, "_regenerate", lambda a, splits: calls.append(splits))
    with pytest.raises(FileNotFoundError, match="ne39-val-abc.npz"):
        common.load_sets(args, "val")
    assert calls == [("val",)]
    (args.outputs / "datasets").mkdir(parents=True)
    np.savez(args.outputs / "datasets" / "ne39-val-abc.npz", x=np.ones((2, 3)), V=np.zeros(2))
    calls.clear()
    val, = common.load_sets(args, "val")
    assert calls == [] and val["x"].shape == (2, 3)


def test_experiment_option_picks_the_data_sets_and_the_model(tmp_path, monkeypatch):
    """``--experiment E`` (classifier_scaling): the data sets named in metrics/E/generate.json and
    models/E unless ``--model`` is given; a study without the option reads ne39's."""
    from zubov_exp.paths import REPO_ROOT

    ap = common.parser("x")
    common.experiment_option(ap)
    base = ["--figures", str(tmp_path / "figs"), "--outputs", str(tmp_path / "out")]
    args = ap.parse_args(base)
    assert common.experiment_of(args) == "ne39" and common.model_path(args) == REPO_ROOT / "models" / "ne39"
    args = ap.parse_args(base + ["--experiment", "ne39_noslip"])
    assert common.model_path(args) == REPO_ROOT / "models" / "ne39_noslip"
    assert common.model_path(ap.parse_args(base + ["--experiment", "ne39_noslip", "--model", "m"])) == Path("m")
    gen = tmp_path / "figs" / "metrics" / "ne39_noslip" / "generate.json"
    gen.parent.mkdir(parents=True)
    gen.write_text(json.dumps({"val_file": "ns-val.npz"}))
    (tmp_path / "out" / "datasets").mkdir(parents=True)
    np.savez(tmp_path / "out" / "datasets" / "ns-val.npz", x=np.ones((3, 2)), V=np.zeros(3))
    monkeypatch.setattr(common, "_regenerate", lambda a, splits: pytest.fail("regenerated"))
    val, = common.load_sets(args, "val")
    assert val["x"].shape == (3, 2)
    assert common.experiment_of(_args(tmp_path)) == "ne39"  # no option: the default


def test_write_result_lands_in_metrics_studies(tmp_path):
    path = common.write_result(_args(tmp_path), "x", {"a": 1})
    assert path == tmp_path / "figs" / "metrics" / "studies" / "x.json"
    assert json.loads(path.read_text()) == {"a": 1}


def test_headline_copies_each_number_from_its_source(tmp_path):
    metrics = tmp_path / "metrics"
    values = {}
    for n, (name, keys) in enumerate(headline.SOURCES.items()):
        for m, (key, (rel, path)) in enumerate(keys.items()):
            src = headline.source(metrics, rel)
            data = json.loads(src.read_text()) if src.exists() else {}
            node, parts, value = data, path.split("."), float(10 * n + m + 0.5)
            for part, nxt in zip(parts, parts[1:] + [None]):
                if nxt is None:
                    if isinstance(node, list):
                        node.extend([None] * (int(part) + 1 - len(node)))
                        node[int(part)] = value
                    else:
                        node[part] = value
                else:
                    empty = [] if nxt.isdigit() else {}
                    node = node.setdefault(part, empty) if isinstance(node, dict) else node[int(part)]
            src.parent.mkdir(parents=True, exist_ok=True)
            src.write_text(json.dumps(data))
            values[(name, key)] = value
    out = headline.main(["--figures", str(tmp_path)])
    for (name, key), value in values.items():
        assert out[name][key] == value
        assert json.loads((metrics / "headline" / f"{name}.json").read_text())[key] == value


def test_headline_names_a_missing_source(tmp_path):
    with pytest.raises(FileNotFoundError, match="ivalues.json"):
        headline.main(["--figures", str(tmp_path)])


def test_every_headline_file_has_the_same_few_keys(tmp_path):
    """dvc metrics show gives each key of any file a column: the same keys everywhere leave
    no empty (-) cell. The rows of the committed metrics, and of a made folder."""
    from zubov_exp.paths import REPO_ROOT

    rows = headline.headline(REPO_ROOT / "paper_figures" / "metrics")
    assert set(rows) == set(headline.SOURCES)
    assert {tuple(sorted(r)) for r in rows.values()} == {("value", "what")}
    assert all(isinstance(r["value"], (int, float)) and r["what"] for r in rows.values())
    committed = REPO_ROOT / "paper_figures" / "metrics" / "headline"
    assert {p.stem for p in committed.glob("*.json")} == set(headline.SOURCES), "rerun the headline stage"


#: the most columns `dvc metrics show` may take (a terminal, a README code block)
MAX_WIDTH = 120


def test_dvc_metrics_show_is_narrow_and_has_no_empty_columns():
    import os
    import shutil
    import subprocess
    import sys

    from zubov_exp.paths import REPO_ROOT

    dvc = shutil.which("dvc", path=str(Path(sys.executable).parent))
    if dvc is None:
        pytest.skip("no dvc beside this python")
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT / "src"), "COLUMNS": "400"}
    p = subprocess.run([dvc, "metrics", "show"], capture_output=True, text=True, cwd=REPO_ROOT, env=env,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.rstrip("\n").splitlines()
    assert max(map(len, lines)) <= MAX_WIDTH, p.stdout
    header, rows = lines[0].split(), [line.split() for line in lines[1:]]
    assert header[:3] == ["Path", "value", "what"], header
    assert len(rows) == len(headline.SOURCES), p.stdout
    for row in rows:  # a '-' is dvc's empty cell: none anywhere
        assert "-" not in row[1:], row
