"""The classifier + regressor pair: its calibration on the ``calib`` split
(:func:`~zubov_exp.models.composite.calibrate_composite`), its folder
(:func:`~zubov_exp.models.composite.save_composite`) and the training of both parts
(:func:`~zubov_exp.models.train.train_composite`), on small random networks."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from zubov_exp.models import NetworkConfig, TrainerConfig, ZubovModel, ZubovNet, load_model
from zubov_exp.models.composite import COMPOSITE_FILE, calibrate_composite, save_composite

LOW, HIGH = np.array([-2.0, -2.0]), np.array([2.0, 2.0])


def _model(output: str, seed: int) -> ZubovModel:
    torch.manual_seed(seed)
    net = ZubovNet(2, NetworkConfig(name="t", depth=2, width=8, output=output), LOW, HIGH)
    return ZubovModel(net, LOW, HIGH, state_names=["x1", "x2"], system="box", alpha=0.1, M=10.0)


def _calib(n: int = 400, seed: int = 0) -> dict:
    """Samples with V < 1 and V = 1."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(LOW, HIGH, (n, 2))
    V = np.where(rng.random(n) < 0.5, 1.0, rng.uniform(0, 0.9, n))
    return {"x": x, "V": V, "kind": np.zeros(n, np.int8)}


@pytest.fixture(scope="module")
def pair():
    return _model("sigmoid", 1), _model("linear", 2)


def test_calibration_meets_the_false_stable_target_on_the_samples(pair):
    clf, reg = pair
    calib = _calib()
    target = 0.05
    model = calibrate_composite(clf, reg, calib, target)
    unstable = calib["V"] >= 1
    score = clf(calib["x"][unstable])
    rate = float(np.mean(score <= model.theta))
    assert rate <= target
    assert model.info["calib_false_stable_rate"] == pytest.approx(rate, abs=1e-12)
    assert model.info["n_calib_unstable"] == int(unstable.sum())
    assert model.info["calibrated_theta"] == pytest.approx(model.theta, abs=1e-15)
    assert list(model.info) == ["false_stable_target", "calibrated_theta",
                                "calib_false_stable_rate", "n_calib_unstable"]


def test_a_fixed_threshold_keeps_the_calibrated_one_on_record(pair):
    clf, reg = pair
    calibrated = calibrate_composite(clf, reg, _calib(), 0.05).theta
    model = calibrate_composite(clf, reg, _calib(), 0.05, threshold=0.45)
    assert model.theta == pytest.approx(0.45, abs=1e-15)
    assert model.info["calibrated_theta"] == pytest.approx(calibrated, abs=1e-15)


def test_a_false_unstable_target_sets_theta_from_the_stable_samples(pair):
    clf, reg = pair
    calib = _calib()
    model = calibrate_composite(clf, reg, calib, 0.05, false_unstable_target=0.1)
    stable = calib["V"] < 1
    rate = float(np.mean(clf(calib["x"][stable]) > model.theta))
    assert rate <= 0.1
    assert model.info["calib_false_unstable_rate"] == pytest.approx(rate, abs=1e-12)
    assert model.info["n_calib_stable"] == int(stable.sum())
    assert model.info["false_unstable_target"] == 0.1


def test_saved_folder_holds_theta_and_the_calibration_record(pair, tmp_path):
    model = calibrate_composite(*pair, _calib(), 0.05, false_unstable_target=0.1)
    folder = save_composite(model, tmp_path / "m")
    meta = json.loads((folder / COMPOSITE_FILE).read_text())
    assert meta == {"theta": model.theta, **model.info}
    assert list(meta)[0] == "theta"
    back = load_model(folder)
    x = np.random.default_rng(3).uniform(LOW, HIGH, (50, 2))
    np.testing.assert_allclose(back(x), model(x), rtol=0, atol=1e-15)  # the same weights
    assert back.info == model.info


@pytest.mark.slow  # imports Lightning (models/train.py): seconds of CPU before the test starts
def test_train_composite_trains_each_part_on_its_rows(pair, tmp_path, monkeypatch):
    """The regressor sees the stable rows, with the PDE term; the classifier every row,
    labelled 1{V >= 1}, with its own network and trainer; the folder is the pair's."""
    import zubov_exp.models.train as train

    clf, reg = pair
    calls = []

    def fake_train_model(train_data, val_data, *, network, trainer, out_dir, f_and_W=None, **kw):
        calls.append({"train": train_data, "network": network, "trainer": trainer,
                      "f_and_W": f_and_W, "out_dir": out_dir, **kw})
        return (reg if network.output == "linear" else clf), {"best_val_loss": 0.0}

    monkeypatch.setattr(train, "train_model", fake_train_model)
    data = _calib(seed=1)
    f_and_W = object()
    model, history, clf_history = train.train_composite(
        data, data, _calib(seed=2), network=NetworkConfig(name="r", output="linear"),
        classifier_network=NetworkConfig(name="c", output="sigmoid"),
        trainer=TrainerConfig(name="reg"), classifier_trainer=TrainerConfig(name="clf"),
        out_dir=tmp_path / "m", false_stable_target=0.05, f_and_W=f_and_W, alpha=0.1)
    r, c = calls
    assert (r["out_dir"], c["out_dir"]) == (tmp_path / "m" / "regressor", tmp_path / "m" / "classifier")
    np.testing.assert_array_equal(r["train"]["V"], data["V"][data["V"] < 1])
    np.testing.assert_array_equal(c["train"]["V"], (data["V"] >= 1).astype(float))
    assert (r["trainer"].name, c["trainer"].name) == ("reg", "clf")
    assert r["f_and_W"] is f_and_W and c["f_and_W"] is None
    assert r["alpha"] == c["alpha"] == 0.1
    assert model.classifier is clf and model.regressor is reg
    assert (tmp_path / "m" / COMPOSITE_FILE).is_file()
    assert load_model(tmp_path / "m").theta == pytest.approx(model.theta, abs=1e-15)
