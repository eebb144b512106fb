"""Algorithm 2: the network, its training, saving/loading, metrics, the PDE residual, plots,
configs. Fast (tiny networks, a few seconds of training)."""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
import torch
import yaml

from zubov_exp.config import ConfigError
from zubov_exp.metrics import error_stats, split_rmse, verdict_confusion
from zubov_exp.models import (
    NetworkConfig,
    TrainerConfig,
    ZubovModel,
    ZubovNet,
    count_parameters,
    load_model,
    save_model,
    train_model,
)
from zubov_exp.models.lightning import ZubovRegressor, zubov_residual
from zubov_exp.paths import CONF_DIR
from zubov_exp.plotting.training import (
    plot_error_hist_box,
    plot_learning_curves,
    plot_network_diagram,
    plot_V_histogram,
)

LOW, HIGH = np.array([-1.5, -1.5]), np.array([1.5, 1.5])
FAST = dict(num_threads=1, early_stopping_patience=None)


def quadratic_data(n: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    x = rng.uniform(LOW, HIGH, (n, 2))
    return {"x": x, "V": np.tanh((x * x).sum(1)), "kind": (rng.random(n) < 0.3).astype(np.int8)}


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A 2 x 16 tanh net fitted to V = tanh(|x|^2) on 2000 points, 30 epochs (+2 L-BFGS)."""
    out = tmp_path_factory.mktemp("trained")
    net = NetworkConfig(name="small", depth=2, width=16)
    tr = TrainerConfig(name="t", lr=1e-2, batch_size=128, max_epochs=30, lbfgs_steps=2, **FAST)
    model, history = train_model(quadratic_data(2000, 0), quadratic_data(500, 1), network=net,
                                 trainer=tr, region_low=LOW, region_high=HIGH, out_dir=out,
                                 alpha=0.1, progress=False, system_name="quadratic", M=200.0)
    return model, history, out


# --- network --------------------------------------------------------------------------------

def test_paper_network_parameter_count_and_shapes():
    net = ZubovNet(20, NetworkConfig(), -np.ones(20), np.ones(20))
    # 20 -> 40, then 15 x (40 -> 40), then 40 -> 1 (weights + biases)
    assert count_parameters(net) == (20 * 40 + 40) + 15 * (40 * 40 + 40) + (40 + 1) == 25481
    assert len(net.hidden) == 16
    v = net(torch.zeros(7, 20, dtype=torch.float64))
    assert v.shape == (7,) and v.dtype == torch.float64
    res = ZubovNet(20, NetworkConfig(residual=True), -np.ones(20), np.ones(20))
    assert count_parameters(res) == 25481
    f32 = ZubovNet(20, NetworkConfig(dtype="float32"), -np.ones(20), np.ones(20))
    assert f32.out.weight.dtype == torch.float32 and f32(torch.zeros(3, 20)).dtype == torch.float64


def test_input_normalisation_maps_region_to_unit_box():
    low, high = np.array([370.0, -1.0]), np.array([380.0, 3.0])
    net = ZubovNet(2, NetworkConfig(depth=1, width=4), low, high)
    z = net.features(torch.as_tensor(np.stack([low, high, (low + high) / 2])))
    np.testing.assert_allclose(z.numpy(), [[-1, -1], [1, 1], [0, 0]], atol=1e-15)
    assert {"center", "halfwidth"} <= set(net.state_dict())


def test_angle_diff_features_invariant_to_common_angle_shift():
    # x = [omega_1, delta_1, omega_2, delta_2, omega_3, delta_3]
    low = np.array([376.0, -1.0, 376.0, -0.5, 376.0, -1.2])
    high = low + np.array([3.0, 2.5, 3.0, 2.5, 3.0, 2.5])
    cfg = NetworkConfig(depth=2, width=8, input="angle_diff", angle_indices=[1, 3, 5])
    net = ZubovNet(6, cfg, low, high)
    assert net.in_features == 5 and count_parameters(net) == (5 * 8 + 8) + (8 * 8 + 8) + 9
    x = torch.as_tensor(np.random.default_rng(0).uniform(low, high, (50, 6)))
    shift = torch.zeros(6, dtype=torch.float64)
    shift[[1, 3, 5]] = 0.7
    torch.testing.assert_close(net(x + shift), net(x), rtol=0, atol=1e-12)
    bump = torch.zeros(6, dtype=torch.float64)
    bump[0] = 0.5  # an omega is not an angle: it must matter
    assert (net(x + bump) - net(x)).abs().max() > 1e-6
    # features: omegas kept, delta_i - delta_3 for i = 1, 2, delta_3 dropped
    z_raw = (net.features(x) * net.halfwidth + net.center).numpy()
    xn = x.numpy()
    expect = np.column_stack(
        [xn[:, 0], xn[:, 1] - xn[:, 5], xn[:, 2], xn[:, 3] - xn[:, 5], xn[:, 4]])
    np.testing.assert_allclose(z_raw, expect, atol=1e-12)


def test_angle_indices_outside_state_raise():
    cfg = NetworkConfig(depth=1, width=4, input="angle_diff", angle_indices=[1, 7])
    with pytest.raises(ValueError, match=r"\[7\] outside the state indices 0..3"):
        ZubovNet(4, cfg, -np.ones(4), np.ones(4))


def test_sigmoid_and_clamp_outputs_lie_in_unit_interval():
    x = torch.as_tensor(np.random.default_rng(1).uniform(-1, 1, (200, 2)), dtype=torch.float64)
    for out in ("sigmoid", "clamp"):
        net = ZubovNet(2, NetworkConfig(depth=1, width=8, output=out), -np.ones(2), np.ones(2))
        with torch.no_grad():
            net.out.bias.fill_(1.5)  # push the raw output above 1
        v = net(x)
        assert v.min() >= 0 and v.max() <= 1
    xg = x.clone().requires_grad_(True)
    net(xg).sum().backward()  # clamp: straight-through, so clipped points still have gradients
    assert net.out.bias.grad.abs().item() > 0


# --- training -------------------------------------------------------------------------------

def test_tiny_training_lowers_validation_loss(trained):
    model, h, out = trained
    assert h["epochs_run"] == 30 == len(h["epoch"]) == len(h["val_loss"]) == len(h["train_loss"])
    assert h["best_val_loss"] < h["initial_val_loss"] / 50, (h["initial_val_loss"],
                                                            h["best_val_loss"])
    assert h["best_val_loss"] <= min(h["val_loss"]) + 1e-15
    assert len(h["lbfgs_val_loss"]) == 2
    print(f"\ntiny training: val MSE {h['initial_val_loss']:.3g} -> {h['best_val_loss']:.3g} in "
          f"{h['seconds_adam']:.1f} s (Adam) + {h['seconds_lbfgs']:.1f} s (L-BFGS)")
    for name in ("model.pt", "model.json", "history.json", "checkpoints/best.ckpt"):
        assert (out / name).is_file(), name
    val = quadratic_data(500, 1)
    mse = float(np.mean((model(val["x"]) - val["V"]) ** 2))
    assert mse == pytest.approx(h["best_val_loss"], rel=1e-9)


def test_training_is_reproducible_and_pde_term_runs(tmp_path):
    """Same seed twice -> identical weights; the PDE term (x' = -x, exact labels) trains."""
    alpha = 0.5

    def f_and_W(x):
        return -x, (x * x).sum(-1)

    rng = np.random.default_rng(3)
    x = rng.uniform(LOW, HIGH, (300, 2))
    data = {"x": x, "V": np.tanh(alpha * (x * x).sum(1) / 2), "kind": np.zeros(300, np.int8)}
    cfg = dict(network=NetworkConfig(depth=2, width=8),
               trainer=TrainerConfig(lr=1e-2, batch_size=100, max_epochs=3, lbfgs_steps=1,
                                     lbfgs_max_iter=3, pde_weight=0.1, **FAST),
               region_low=LOW, region_high=HIGH, f_and_W=f_and_W, alpha=alpha, progress=False)
    m1, h1 = train_model(data, data, out_dir=tmp_path / "a", **cfg)
    m2, _ = train_model(data, data, out_dir=tmp_path / "b", **cfg)
    np.testing.assert_array_equal(m1(x), m2(x))
    assert len(h1["train_pde"]) == 3 and all(np.isfinite(h1["train_pde"]))
    with pytest.raises(ValueError, match="pde_weight=0.1 > 0 needs f_and_W"):
        train_model(data, data, out_dir=tmp_path / "c", **{**cfg, "f_and_W": None})


def test_train_model_rejects_bad_data(tmp_path):
    bad = quadratic_data(50, 0)
    bad["V"] = bad["V"] * 2.0
    with pytest.raises(ValueError, match=r"train\['V'\] must lie in \[0, 1\]"):
        train_model(bad, quadratic_data(20, 1), network=NetworkConfig(depth=1, width=4),
                    trainer=TrainerConfig(max_epochs=1, **FAST), region_low=LOW,
                    region_high=HIGH, out_dir=tmp_path, progress=False)


# --- saving and loading ---------------------------------------------------------------------

def test_save_load_round_trip_and_copied_folder(trained, tmp_path):
    model, _, out = trained
    x = np.random.default_rng(5).uniform(LOW, HIGH, (300, 2))
    again = load_model(out)
    np.testing.assert_array_equal(again(x), model(x))
    moved = tmp_path / "elsewhere" / "model"  # only the two model files travel
    moved.mkdir(parents=True)
    for name in ("model.pt", "model.json"):
        shutil.copy2(out / name, moved / name)
    copied = load_model(moved)
    np.testing.assert_array_equal(copied(x), model(x))
    assert copied.system == "quadratic" and copied.alpha == 0.1 and copied.M == 200.0
    assert copied.network == model.network and copied.state_names == ["x1", "x2"]
    text = (out / "model.json").read_text()
    assert str(out) not in text and str(tmp_path) not in text  # no paths stored
    json.loads(text)


def test_saved_paper_model_is_small(tmp_path):
    net = ZubovNet(20, NetworkConfig(), -np.ones(20), np.ones(20))
    folder = save_model(ZubovModel(net, -np.ones(20), np.ones(20)), tmp_path / "m")
    size = sum(p.stat().st_size for p in folder.iterdir())
    assert size < 25481 * 8 + 50_000, size  # float64 weights + small overhead
    x = np.random.default_rng(0).uniform(-1, 1, (10, 20))
    fresh = ZubovModel(net, -np.ones(20), np.ones(20))
    np.testing.assert_array_equal(load_model(folder)(x), fresh(x))


def test_load_model_names_missing_files(tmp_path):
    (tmp_path / "model.json").write_text("{}")
    with pytest.raises(FileNotFoundError, match=r"missing \['model.pt'\]"):
        load_model(tmp_path)


def test_model_rejects_bad_shape_and_nan(trained):
    model = trained[0]
    with pytest.raises(ValueError, match=r"shape \(N, 2\) or \(2,\).*got shape \(5, 3\)"):
        model(np.zeros((5, 3)))
    x = np.zeros((4, 2))
    x[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"row 2, state 'x2' is nan"):
        model(x)
    assert model(np.zeros(2)).shape == (1,)
    x = np.array([[0.0, 0.0], [1.5, 1.5]])  # V = 0 and V = tanh(4.5) = 0.9998
    inside = model.predict_doa(x, level=0.9)
    assert inside.dtype == bool and inside.tolist() == [True, False]
    np.testing.assert_array_equal(model.predict_doa(x), model(x) < 0.99)
    with pytest.raises(ValueError, match="level must lie in"):
        model.predict_doa(np.zeros(2), level=1.5)


def test_models_package_does_not_import_lightning():
    code = "import sys, zubov_exp.models; assert 'lightning' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# --- metrics --------------------------------------------------------------------------------

def test_error_stats_by_hand():
    s = error_stats([0.1, -0.2, 0.3, 0.0], [0.0, 0.0, 0.0, 0.0])
    # sorted errors -0.2, 0, 0.1, 0.3: p25 at position 0.75, p75 at position 2.25
    assert s["n"] == 4
    assert s["rmse"] == pytest.approx(np.sqrt(0.14 / 4))
    assert s["mean"] == pytest.approx(0.05)
    assert s["p25"] == pytest.approx(-0.05) and s["p75"] == pytest.approx(0.15)
    assert s["max_abs"] == pytest.approx(0.3)
    with pytest.raises(ValueError, match=r"shape \(3,\) but true has shape \(2,\)"):
        error_stats([1, 2, 3], [1, 2])
    with pytest.raises(ValueError, match="pred must be finite; entry 1 is nan"):
        error_stats([1, np.nan], [1, 2])


def test_verdict_confusion_by_hand():
    true_V = [0.2, 0.5, 1.0, 1.0, 0.995, 1.0]
    pred_V = [0.1, 0.995, 0.98, 1.01, 0.97, 1.0]
    c = verdict_confusion(pred_V, true_V, level=0.99)
    assert (c["tp"], c["fp"], c["fn"], c["tn"], c["n"]) == (2, 1, 1, 2, 6)
    assert c["false_stable_rate"] == pytest.approx(1 / 3)
    assert c["false_unstable_rate"] == pytest.approx(1 / 3)
    assert c["accuracy"] == pytest.approx(4 / 6)
    assert np.isnan(verdict_confusion([0.1], [0.5], 0.99)["false_stable_rate"])  # no unstable
    with pytest.raises(ValueError, match="level must lie in"):
        verdict_confusion(pred_V, true_V, level=0.0)


def test_split_rmse_by_hand():
    true = np.array([0.1, 0.99, 0.5, 1.0])
    pred = true + np.array([0.1, 0.2, 0.3, 0.4])
    s = split_rmse(pred, true, kind=[0, 0, 1, 1])
    assert s["rmse_uniform"] == pytest.approx(np.sqrt((0.01 + 0.04) / 2))
    assert s["rmse_trajectory"] == pytest.approx(np.sqrt((0.09 + 0.16) / 2))
    assert s["rmse_inner"] == pytest.approx(np.sqrt((0.01 + 0.09) / 2))
    assert s["rmse_outer"] == pytest.approx(np.sqrt((0.04 + 0.16) / 2))
    counts = (s["n_uniform"], s["n_trajectory"], s["n_inner"], s["n_outer"], s["n_all"])
    assert counts == (2, 2, 2, 2, 4)
    assert np.isnan(split_rmse([0.5], [0.5], [0])["rmse_trajectory"])
    with pytest.raises(ValueError, match="entry 1 is 2"):
        split_rmse(pred, true, kind=[0, 2, 1, 1])


# --- Zubov PDE residual ---------------------------------------------------------------------

def test_pde_residual_vanishes_on_exact_solution():
    """x' = -x, W = |x|^2: I = |x|^2 / 2, V = tanh(alpha |x|^2 / 2) solves Zubov's equation."""
    alpha = 0.3

    def f_and_W(x):
        return -x, (x * x).sum(-1)

    x = torch.as_tensor(np.random.default_rng(2).uniform(-3, 3, (100, 2)))
    exact = zubov_residual(lambda y: torch.tanh(alpha * (y * y).sum(-1) / 2), x, f_and_W, alpha)
    assert exact.abs().max() < 1e-14
    wrong = zubov_residual(lambda y: torch.tanh(alpha * (y * y).sum(-1)), x, f_and_W, alpha)
    assert wrong.abs().max() > 1e-2

    # the formula, on a random network, against a central difference along f
    net = ZubovNet(2, NetworkConfig(depth=2, width=8), [-3, -3], [3, 3])
    r = zubov_residual(net, x, f_and_W, alpha).detach()
    h = 1e-6
    with torch.no_grad():
        f, w = f_and_W(x)
        v = net(x)
        fd = (net(x + h * f) - net(x - h * f)) / (2 * h) + alpha * w * (1 - v * v)
    torch.testing.assert_close(r, fd, rtol=1e-6, atol=1e-7)

    # the training term uses only the rows with label V < 1
    mod = ZubovRegressor(net, TrainerConfig(pde_weight=1.0), f_and_W=f_and_W, alpha=alpha)
    labels = torch.ones(100, dtype=torch.float64)
    labels[:10] = 0.5
    torch.testing.assert_close(mod.pde_loss(x, labels).detach(), (r[:10] ** 2).mean())
    assert mod.pde_loss(x, torch.ones(100, dtype=torch.float64)).item() == 0.0


# --- plots ----------------------------------------------------------------------------------

def test_plots_write_png(trained, tmp_path):
    model, history, _ = trained
    val = quadratic_data(500, 1)
    paths = [
        plot_error_hist_box(model(val["x"]) - val["V"], tmp_path / "err.png"),
        plot_learning_curves(history, tmp_path / "curves.png"),
        plot_network_diagram(16, 40, 20, tmp_path / "net.png"),
        plot_V_histogram(np.concatenate([val["V"], np.ones(20)]), tmp_path / "vhist.png"),
    ]
    for p in paths:
        assert p.is_file() and p.stat().st_size > 5000 and p.read_bytes()[:4] == b"\x89PNG"


# --- configs --------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, pattern", [
    ({"depth": 0}, r"network.depth must be an integer >= 1, got 0"),
    ({"width": 2.5}, r"network.width must be an integer >= 1, got 2.5"),
    ({"activation": "sigmoidx"}, r"network.activation must be one of .*'sigmoidx'"),
    ({"output": "softmax"}, r"network.output .*'softmax'"),
    ({"dtype": "float16"}, r"network.dtype .*'float16'"),
    ({"angle_indices": [1, 1]}, r"at least 2 distinct .*\[1, 1\]"),
])
def test_bad_network_config_raises(kwargs, pattern):
    with pytest.raises(ConfigError, match=pattern):
        NetworkConfig(**kwargs)


@pytest.mark.parametrize("kwargs, pattern", [
    ({"lr": -1e-3}, r"trainer.lr must be a positive finite number, got -0.001"),
    ({"batch_size": 0}, r"trainer.batch_size must be an integer >= 1, got 0"),
    ({"max_epochs": -5}, r"trainer.max_epochs .* got -5"),
    ({"optimizer": "sgd"}, r"trainer.optimizer must be one of .*'sgd'"),
    ({"schedule": "step"}, r"trainer.schedule .*'step'"),
    ({"loss": "huber"}, r"trainer.loss .*'huber'"),
    ({"pde_weight": -1.0}, r"trainer.pde_weight must be a finite number >= 0, got -1.0"),
    ({"lr_min": 0.1}, r"trainer.lr_min must be below trainer.lr=0.001, got 0.1"),
    ({"accelerator": "tpu"}, r"trainer.accelerator .*'tpu'"),
])
def test_bad_trainer_config_raises(kwargs, pattern):
    with pytest.raises(ConfigError, match=pattern):
        TrainerConfig(**kwargs)


#: fields whose one default is the dataclass's (no conf file repeats them)
LEFT_TO_DATACLASS = {"network": set(), "trainer": {"num_threads"}}


@pytest.mark.parametrize("group, cls", [("network", NetworkConfig), ("trainer", TrainerConfig)])
def test_yaml_keys_equal_dataclass_fields(group, cls):
    files = sorted((CONF_DIR / group).glob("*.yaml"))
    assert files, f"no conf/{group}/*.yaml"
    names = {f.name for f in dataclasses.fields(cls)} - LEFT_TO_DATACLASS[group]
    for path in files:
        data = yaml.safe_load(path.read_text())
        assert set(data) == names, (path.name, set(data) ^ names)
        assert cls(**data).name == path.stem
    paper = NetworkConfig(**yaml.safe_load((CONF_DIR / "network" / "paper.yaml").read_text()))
    assert (paper.depth, paper.width, paper.activation, paper.output) == (16, 40, "tanh", "linear")


def test_angle_trig_features_are_periodic_and_shift_invariant():
    dim, ang = 6, [1, 3, 5]
    low, high = -np.ones(dim), np.ones(dim)
    cfg = NetworkConfig(depth=2, width=8, input="angle_trig", angle_indices=ang)
    net = ZubovNet(dim, cfg, low, high)
    assert net.in_features == 3 + 2 * 2  # 3 speeds, (sin, cos) of 2 angle differences
    x = torch.as_tensor(np.random.default_rng(0).uniform(-1, 1, (50, dim)))
    base = net(x)
    shifted = x.clone()
    shifted[:, ang] += 0.7  # common shift of every angle
    torch.testing.assert_close(net(shifted), base, rtol=0, atol=1e-12)
    slipped = x.clone()
    slipped[:, 3] += 2 * np.pi  # one machine slips a pole
    torch.testing.assert_close(net(slipped), base, rtol=0, atol=1e-12)
    moved = x.clone()
    moved[:, 0] += 0.3  # a speed is not an angle: the value must change
    assert (net(moved) - base).abs().max() > 1e-6


@pytest.mark.parametrize("inp", ["angle_diff", "angle_trig"])
def test_angle_inputs_need_angle_indices(inp):
    cfg = NetworkConfig(depth=1, width=4, input=inp)  # None: to be taken from the system
    with pytest.raises(ConfigError, match=rf"network.input='{inp}' needs network.angle_indices"):
        ZubovNet(3, cfg, -np.ones(3), np.ones(3))


def test_angle_indices_come_from_the_system():
    from zubov_exp import load_system

    ne39, vdp = load_system("ne39"), load_system("vdp")
    cfg = NetworkConfig(depth=1, width=4, input="angle_trig")
    assert cfg.for_system(ne39).angle_indices == [i for i, n in enumerate(ne39.state_names)
                                                  if n.startswith("delta_")]
    assert NetworkConfig(depth=1, width=4).for_system(vdp).angle_indices is None  # not needed
    with pytest.raises(ConfigError, match=r"system 'vdp' has no angle_indices"):
        cfg.for_system(vdp)


def test_training_log_carries_no_advertisements(tmp_path, caplog):
    """Lightning's "Tip: try installing litlogger / litmodels" lines are dropped; its other
    messages (here the accelerator report) still reach the log."""
    import logging

    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, (64, 2))
    data = {"x": x, "V": np.tanh((x ** 2).sum(1)), "kind": np.zeros(64, np.int8)}
    with caplog.at_level(logging.INFO):
        train_model(data, data, network=NetworkConfig(depth=1, width=4),
                    trainer=TrainerConfig(max_epochs=1, **FAST), region_low=-np.ones(2),
                    region_high=np.ones(2), out_dir=tmp_path, progress=True)
    text = "\n".join(r.getMessage() for r in caplog.records)
    assert "GPU available" in text
    assert "litlogger" not in text and "litmodels" not in text and "Tip:" not in text
