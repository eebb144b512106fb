"""Algorithm 2 end to end on small sizes: labels, resumable data, training, MLflow, export."""

import numpy as np
import pytest

from zubov_exp import load_system, zubov_values
from zubov_exp.data import build_dataset
from zubov_exp.point_kinds import PointKind

KIND_STABLE_TRAJ, KIND_UNSTABLE_TRAJ = PointKind.STABLE_TRAJ, PointKind.UNSTABLE_TRAJ

#: a trained V_NN must at least halve the error of the best constant (the training mean), i.e.
#: explain three quarters of the label variance
BASELINE_FACTOR = 0.5


@pytest.fixture(scope="module")
def vdp_data(tmp_path_factory):
    s = load_system("vdp")
    d = build_dataset(s, s.region, n_traj=400, seed=5, alpha=0.1, M=200.0, k=4,
                      folder=tmp_path_factory.mktemp("ds"), shard_size=150, record_t=40.0,
                      unstable_points=2)
    return s, d


def test_trajectory_labels_equal_algorithm1_at_those_points(vdp_data):
    s, d = vdp_data
    rows = np.nonzero(d["kind"] == KIND_STABLE_TRAJ)[0]
    assert rows.size > 300
    res = zubov_values(s, d["x"][rows], M=200.0, alpha=0.1, rtol=1e-10, atol=1e-12)
    assert res.converged.all()
    err = np.abs(res.V - d["V"][rows])
    print(f"max |label - V(x(t_k))| over {rows.size} points: {err.max():.2e}")
    assert err.max() < 1e-5


def test_labels_spread_below_the_start_value(vdp_data):
    _, d = vdp_data
    traj = d["kind"] == KIND_STABLE_TRAJ
    V0 = d["V"][d["kind"] == PointKind.SAMPLE][d["traj"][traj]]  # sample rows are S_0 in order
    assert np.all(d["V"][traj] < V0 + 1e-12)
    per = np.bincount(d["traj"][traj])
    assert per.max() == 4
    # stratified targets: each trajectory's labels fall in distinct quarters of (0, V0)
    q = np.floor(4 * d["V"][traj] / V0).astype(int)
    assert np.mean([len(set(q[d["traj"][traj] == i])) == 4 for i in np.unique(d["traj"][traj])]) > 0.9


def test_unstable_trajectory_points_are_truly_unstable(vdp_data):
    s, d = vdp_data
    rows = np.nonzero(d["kind"] == KIND_UNSTABLE_TRAJ)[0][:100]
    assert rows.size > 50 and np.all(d["V"][rows] == 1.0)
    res = zubov_values(s, d["x"][rows], M=200.0)
    assert np.all(res.V == 1.0)


def test_interrupted_generation_resumes_to_the_same_data(tmp_path, monkeypatch):
    import zubov_exp.data.generate as gen

    s = load_system("vdp")
    kw = dict(n_traj=300, seed=9, alpha=0.1, M=200.0, k=4, shard_size=100, record_t=40.0)
    full = build_dataset(s, s.region, folder=tmp_path / "full", **kw)
    real = gen.generate_rows
    calls = {"n": 0}

    def dying(*a, **k):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt  # killed during the second shard
        return real(*a, **k)

    monkeypatch.setattr(gen, "generate_rows", dying)
    with pytest.raises(KeyboardInterrupt):
        build_dataset(s, s.region, folder=tmp_path / "cut", **kw)
    monkeypatch.setattr(gen, "generate_rows", real)
    resumed = build_dataset(s, s.region, folder=tmp_path / "cut", **kw)
    assert set(full) == set(resumed)
    for key in set(full) - {"wall_time"}:  # wall_time is a measurement, not data
        np.testing.assert_array_equal(full[key], resumed[key], err_msg=key)


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_pipeline_trains_logs_to_mlflow_and_exports(app_cfg, tmp_path):
    from zubov_exp.app import run
    from zubov_exp.models import load_model

    # vdp_nn at toy sizes, as one regressor (the paper's Algorithm 2)
    cfg = app_cfg("data.n_traj=200", "data.n_traj_train=200", "data.boundary_pairs=0",
                  "data.calib=false", "model.kind=regressor", "trainer=tiny",
                  "trainer.max_epochs=60", "trainer.lbfgs_steps=0",
                  f"evaluate.export={tmp_path}/exported", "levelcurves.n=21",
                  experiment="vdp_nn")
    out = run(cfg, ["+experiment=vdp_nn"])
    assert out["generate"]["train_size"] > 200
    assert out["train"]["best_val_loss"] < out["train"]["initial_val_loss"]
    ev = out["evaluate"]
    assert ev["val_n"] == out["generate"]["val_size"]
    # an independent baseline: the constant that fits the training labels best (their mean)
    (train_file,) = (tmp_path / "outputs/datasets").glob("vdp-train-*.npz")
    (val_file,) = (tmp_path / "outputs/datasets").glob("vdp-val-*.npz")
    V_val = np.load(val_file)["V"]
    baseline = float(np.sqrt(np.mean((V_val - np.load(train_file)["V"].mean()) ** 2)))
    print(f"val RMSE {ev['val_rmse']:.4f}, training-mean baseline {baseline:.4f}")
    assert ev["val_rmse"] < BASELINE_FACTOR * baseline
    model = load_model(tmp_path / "exported")
    assert model(np.zeros((3, 2))).shape == (3,)
    for stem in ("vdp_V_histogram", "vdp_learning_curves", "vdp_network", "vdp_error_hist_box",
                 "vdp_levelcurves_nn"):
        assert (tmp_path / "figures" / f"{stem}.png").stat().st_size > 5000, stem

    import mlflow

    mlflow.set_tracking_uri(f"sqlite:///{tmp_path}/mlflow.db")
    runs = mlflow.search_runs(experiment_names=["vdp"])
    assert runs["metrics.evaluate.val_rmse"].iloc[0] == pytest.approx(ev["val_rmse"])
    assert runs["metrics.train.n_parameters"].iloc[0] == out["train"]["n_parameters"]


def test_calibrated_threshold_bounds_false_stable_rate():
    from zubov_exp.models.composite import calibrate_threshold

    s = np.random.default_rng(0).uniform(0, 1, 1000)
    th = calibrate_threshold(s, 0.01)
    assert (s <= th).mean() <= 0.01 and th <= 0.5
    assert calibrate_threshold(np.full(10, 0.9), 0.0) < 0.9
    assert calibrate_threshold(np.full(10, 0.9), 0.5) == 0.5  # never above 0.5


def test_calibrated_threshold_bounds_false_unstable_rate():
    from zubov_exp.models.composite import calibrate_false_unstable

    s = np.random.default_rng(1).uniform(0, 1, 1000)
    for target in (0.015, 0.02, 0.1):
        th = calibrate_false_unstable(s, target)
        assert (s > th).mean() <= target  # at most the target above it ...
        assert (s >= th).mean() > target  # ... and the smallest such sampled value
    assert calibrate_false_unstable(np.full(10, 0.3), 0.05) == 0.3  # ties: none above


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_classifier_regressor_pipeline_round_trip(app_cfg, tmp_path):
    from zubov_exp.app import run
    from zubov_exp.models import load_model
    from zubov_exp.models.composite import CompositeModel

    cfg = app_cfg("data.n_traj=200", "data.n_traj_train=200", "data.boundary_pairs=20",
                  "trainer=tiny", "trainer.lbfgs_steps=0", "trainer@model.classifier_trainer=tiny",
                  "model.kind=classifier_regressor", "data.calib=true", "data.unstable_points_train=2",
                  f"evaluate.export={tmp_path}/exported", "levelcurves.n=21",
                  "tracking.enabled=false", experiment="vdp_nn")
    out = run(cfg)
    assert 0 < out["train"]["theta"] <= 0.5
    model = load_model(tmp_path / "exported")
    assert isinstance(model, CompositeModel)
    x = np.random.default_rng(0).uniform(-3, 3, (500, 2))
    V = model(x)
    score = model.unstable_score(x)
    assert np.all(V[score > model.theta] == 1.0)
    assert np.all((V[score <= model.theta] >= 0) & (V[score <= model.theta] <= 1))
    assert out["evaluate"]["val_n"] == out["generate"]["val_size"]


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_threshold_calibrated_to_a_false_unstable_target(app_cfg, tmp_path):
    """``model.false_unstable_target``: theta leaves at most that share of the calibration
    set's stable uniform samples above it, and is the smallest such score (counted here from
    the exported model and the calibration set itself)."""
    import json

    from zubov_exp.app import run
    from zubov_exp.models import load_model

    cfg = app_cfg("data.n_traj=200", "data.n_traj_train=200", "data.boundary_pairs=20",
                  "trainer=tiny", "trainer.lbfgs_steps=0", "trainer@model.classifier_trainer=tiny",
                  "model.kind=classifier_regressor", "data.calib=true", "model.threshold=null",
                  "model.false_unstable_target=0.05", f"evaluate.export={tmp_path}/exported",
                  "levelcurves.n=21", "tracking.enabled=false", experiment="vdp_nn")
    out = run(cfg)
    model = load_model(tmp_path / "exported")
    calib = np.load(tmp_path / "outputs" / "datasets" / out["generate"]["calib_file"])
    stable = (calib["kind"] == 0) & (calib["V"] < 1)
    score = model.unstable_score(calib["x"][stable])
    assert np.mean(score > model.theta) <= 0.05 < np.mean(score >= model.theta)
    info = json.loads((tmp_path / "exported" / "composite.json").read_text())
    assert info["false_unstable_target"] == 0.05
    assert info["calib_false_unstable_rate"] == pytest.approx(np.mean(score > model.theta))
    assert out["train"]["theta"] == model.theta


def test_classifier_regressor_needs_calibration_set(app_cfg):
    from zubov_exp.config import ConfigError, validate

    with pytest.raises(ConfigError, match="needs data.calib=true"):
        validate(app_cfg("model.kind=classifier_regressor", "data.calib=false", experiment="vdp_nn"))


def test_bisection_points_close_in_on_the_exact_boundary(vdp, vdp_cycle):
    from zubov_exp.analysis import polyline_distance
    from zubov_exp.data.boundary import bisect_boundary, pair_up
    from zubov_exp.samplers import sample_box

    x = sample_box(vdp.region, 400, seed=4)
    V = zubov_values(vdp, x, M=200.0).V
    s, u = pair_up(x[V < 1], x[V >= 1], vdp.region, 60, np.random.default_rng(0))
    b = bisect_boundary(vdp, s, u, 12, M=200.0)
    assert len(b["V"]) == 60 * 12
    last = b["x"][-60:]  # the last midpoints lie within the final bracket
    dist = polyline_distance(last, vdp_cycle)
    assert np.all(dist <= b["width"] + 1e-6)
    assert np.median(b["width"]) < 0.01


def test_predict_cli_on_a_saved_model(tmp_path):
    from zubov_exp.models import load_model
    from zubov_exp.paths import REPO_ROOT
    from zubov_exp.predict import main

    folder = REPO_ROOT / "models" / "vdp"
    if not folder.exists():
        pytest.skip("models/vdp not exported yet (python -m zubov_exp +experiment=vdp_nn)")
    x = np.array([[0.0, 0.1], [2.9, 2.9], [-0.5, 0.5]])
    np.save(tmp_path / "x.npy", x)
    assert main([str(folder), str(tmp_path / "x.npy"), "--out", str(tmp_path / "v.csv")]) == 0
    out = np.loadtxt(tmp_path / "v.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(out[:, 0], load_model(folder)(x), rtol=1e-7)
    assert out[0, 1] == 1 and out[1, 1] == 0  # near the origin: inside; far corner: outside
    np.savetxt(tmp_path / "bad.csv", np.zeros((2, 3)), delimiter=",")
    assert main([str(folder), str(tmp_path / "bad.csv")]) == 2


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_classifier_can_have_its_own_architecture(app_cfg, tmp_path):
    from zubov_exp.app import run
    from zubov_exp.models import load_model

    cfg = app_cfg("data.n_traj=150", "data.n_traj_train=150", "data.boundary_pairs=20",
                  "trainer=tiny", "trainer@model.classifier_trainer=tiny",
                  "model.kind=classifier_regressor", "data.calib=true", "network=wide",
                  "network@model.classifier=paper", f"evaluate.export={tmp_path}/m",
                  "levelcurves.n=11", "tracking.enabled=false", experiment="vdp_nn")
    run(cfg)
    model = load_model(tmp_path / "m")
    assert (model.classifier.network.depth, model.classifier.network.width) == (16, 40)
    assert model.classifier.network.output == "sigmoid"
    assert (model.regressor.network.depth, model.regressor.network.width) == (6, 128)


def test_command_line_reaches_the_classifier(app_cfg, monkeypatch):
    """``+experiment=ne39 model.classifier.width=20``: the network the classifier is trained
    with (what ``run_train`` hands to ``train_model``) is the composed one, and the angle
    inputs of both networks take NE39's angle indices (a system fact)."""
    import zubov_exp.app.learning as learning
    import zubov_exp.models.train as train
    from zubov_exp.app.context import Context
    from zubov_exp.config import validate
    from zubov_exp.data.datasets import DataSets
    from zubov_exp.systems.registry import build_system

    cfg = app_cfg("model.classifier.width=20", "model.classifier.depth=3",
                  "+trainer@model.classifier_trainer=tiny", "model.classifier_trainer.lbfgs_steps=3",
                  experiment="ne39")
    ctx = Context(validate(cfg), build_system(cfg.system))
    fake = {"x": np.zeros((4, 20)), "V": np.array([0.2, 0.5, 1.0, 1.0]), "kind": np.zeros(4, np.int8)}
    monkeypatch.setattr(DataSets, "load", lambda _self, _split, _part="all": dict(fake))
    nets = []

    class Stop(Exception):
        pass

    trainers = []

    def no_training(train_data, val_data, *, network, trainer, **kw):
        nets.append(network)
        trainers.append(trainer)
        if len(nets) == 2:
            raise Stop  # the classifier's call: enough seen
        return type("M", (), {"net": None})(), {}

    monkeypatch.setattr(train, "train_model", no_training)
    with pytest.raises(Stop):
        learning.run_train(ctx)
    regressor, classifier = nets
    angles = list(range(1, 20, 2))
    assert (regressor.name, regressor.depth, regressor.width) == ("trig_4x80", 4, 80)
    assert (classifier.name, classifier.depth, classifier.width) == ("trig", 3, 20)
    assert classifier.output == "sigmoid" and regressor.output == "linear"
    assert classifier.angle_indices == angles and regressor.angle_indices == angles
    # the classifier's own trainer (tiny, L-BFGS from the command line); the regressor's is
    # the experiment's
    assert (trainers[1].name, trainers[1].lbfgs_steps) == ("tiny", 3)
    assert trainers[0].name == cfg.trainer.name != "tiny"


def test_unknown_classifier_network_is_rejected(app_cfg):
    from hydra.errors import ConfigCompositionException

    with pytest.raises(ConfigCompositionException, match=r"Could not find 'network/papr'"):
        app_cfg("network@model.classifier=papr", experiment="ne39")
    with pytest.raises(ConfigCompositionException, match=r"Could not find 'network/papr'"):
        app_cfg("+network@model.classifier=papr", experiment="vdp")  # no classifier default
