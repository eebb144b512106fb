"""experiments/mlflow_screenshots.py: the MLflow compare view of a sweep's children, shot in
headless Chromium from a real `mlflow server`, is a picture of the runs and not a blank page;
without Chromium the script says so and does nothing."""

from __future__ import annotations

import importlib.util
import json

import pytest

from zubov_exp.paths import REPO_ROOT


def _script():
    spec = importlib.util.spec_from_file_location("mlflow_screenshots",
                                                  REPO_ROOT / "experiments" / "mlflow_screenshots.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_without_chromium_the_script_says_so(monkeypatch, capsys, tmp_path):
    ms = _script()
    monkeypatch.setattr(ms, "find_browser", lambda: None)
    assert ms.main(["--out", str(tmp_path)]) == 0
    assert "no chromium on PATH" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


def _picture_stats(path):
    from PIL import Image

    img = Image.open(path).convert("RGB")
    small = img.resize((img.width // 4, img.height // 4))
    px = list(small.getdata())
    non_white = sum(1 for r, g, b in px if min(r, g, b) < 235) / len(px)
    vivid = sum(1 for r, g, b in px if max(r, g, b) - min(r, g, b) > 120) / len(px)  # plot lines, colour bar
    return img.size, non_white, vivid, len(set(px))


@pytest.mark.slow
def test_compare_view_of_a_sweep_is_not_blank(tmp_path):
    ms = _script()
    browser = ms.find_browser()
    if browser is None:
        pytest.skip("no chromium on PATH (Debian: apt-get install -y chromium): the MLflow screenshot is not tested")
    from mlflow.tracking import MlflowClient

    from zubov_exp.tracking_import import import_metrics

    metrics = tmp_path / "metrics"
    for d, w, rmse in [(2, 10, 0.13), (2, 80, 0.09), (16, 40, 0.15), (16, 80, 0.11)]:
        (metrics / f"abl_size_d{d}_w{w}").mkdir(parents=True)
        (metrics / f"abl_size_d{d}_w{w}" / "evaluate.json").write_text(json.dumps({"val_rmse": rmse, "level": 0.99}))
    uri = f"sqlite:///{tmp_path}/store/mlflow.db"
    import_metrics(metrics, uri)
    client = MlflowClient(uri)
    out = tmp_path / "compare.png"
    with ms.mlflow_server(uri) as base:
        assert ms.shoot_compare(browser, base, client, "ablation_size", out, ["network.depth", "network.width"],
                                ["evaluate.val_rmse"], timeout=180)
    size, non_white, vivid, colours = _picture_stats(out)
    assert size == (1900, 1500)
    assert non_white > 0.02, f"only {non_white:.1%} of the picture is not white"
    assert vivid > 0.001, f"no plot colours ({vivid:.2%} vivid pixels): the parallel coordinates did not draw"
    assert colours > 200
    assert not ms.shoot_compare(browser, "http://127.0.0.1:9", client, "no_such_experiment", tmp_path / "x.png",
                                [], [])
