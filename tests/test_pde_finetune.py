"""The PDE fine-tuning phase of training (``trainer.pde_finetune_epochs``): the data loss
alone first, then data + Zubov-PDE loss at a low learning rate. Fast (tiny networks)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from zubov_exp.config import ConfigError
from zubov_exp.models import NetworkConfig, TrainerConfig, train_model
from zubov_exp.models.lightning import zubov_residual

LOW, HIGH = np.array([-1.5, -1.5]), np.array([1.5, 1.5])
ALPHA = 2.0


def data(n: int, seed: int) -> dict:
    """Labels V = tanh(|x|^2): Zubov's V for f = -x, W = |x|^2 and alpha = 2."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(LOW, HIGH, (n, 2))
    return {"x": x, "V": np.tanh((x * x).sum(1)), "kind": np.zeros(n, np.int8)}


def f_and_W(x: torch.Tensor):
    # W twice the labels' one: the PDE's solution is tanh(2 |x|^2), not the labels, so the
    # PDE term pulls the network away from the data-only fit
    return -x, 2.0 * (x * x).sum(-1)


def _train(tmp_path, name: str, **kw):
    tr = TrainerConfig(name=name, lr=1e-2, batch_size=128, max_epochs=4, num_threads=1,
                       early_stopping_patience=None, **kw)
    return train_model(data(800, 0), data(300, 1), network=NetworkConfig(depth=2, width=16),
                       trainer=tr, region_low=LOW, region_high=HIGH, out_dir=tmp_path / name,
                       f_and_W=f_and_W, alpha=ALPHA, progress=False)


def _pde_mse(model, x: np.ndarray) -> float:
    r = zubov_residual(model.net, torch.as_tensor(x), f_and_W, ALPHA, create_graph=False)
    return float((r * r).mean())


def test_finetune_phase_follows_a_data_only_phase_and_adds_the_pde_term(tmp_path):
    plain, h0 = _train(tmp_path, "plain")
    tuned, h1 = _train(tmp_path, "tuned", pde_weight=1.0, pde_finetune_epochs=3,
                       pde_finetune_lr=1e-3)
    # phase 1 fits the data loss alone: the same curve as training without any PDE term
    assert not h1.get("train_pde")
    np.testing.assert_allclose(h1["val_loss"], h0["val_loss"], rtol=1e-10)
    assert "finetune_epoch" not in h0
    # phase 2 runs its epochs on data + pde_weight * PDE
    assert h1["finetune_epoch"] == [1, 2, 3]
    np.testing.assert_allclose(
        h1["finetune_train_loss"],
        np.add(h1["finetune_train_data"], h1["finetune_train_pde"]), rtol=1e-10)
    assert min(h1["finetune_train_pde"]) > 0
    # ... which lowers the PDE residual of the returned network (its last weights)
    xv = data(300, 1)["x"]
    assert _pde_mse(tuned, xv) < 0.8 * _pde_mse(plain, xv)
    assert h1["best_val_loss"] == pytest.approx(h1["finetune_val_loss"][-1], rel=1e-10)
    assert tuned.extra["seconds_finetune"] > plain.extra["seconds_finetune"]


@pytest.mark.parametrize("kw, msg", [
    ({"pde_weight": 1.0, "pde_finetune_epochs": -1},
     r"trainer.pde_finetune_epochs must be an integer >= 0, got -1"),
    ({"pde_weight": 1.0, "pde_finetune_epochs": 2.5},
     r"trainer.pde_finetune_epochs must be an integer >= 0, got 2.5"),
    ({"pde_weight": 1.0, "pde_finetune_lr": 0.0},
     r"trainer.pde_finetune_lr must be a positive finite number, got 0.0"),
    ({"pde_weight": 1.0, "pde_finetune_lr": float("nan")},
     r"trainer.pde_finetune_lr must be a positive finite number, got nan"),
    ({"pde_weight": 1.0, "lr": 1e-3, "pde_finetune_lr": 1e-3},
     r"trainer.pde_finetune_lr must be below trainer.lr=0.001, got 0.001"),
    ({"pde_finetune_epochs": 5},
     r"trainer.pde_finetune_epochs=5 needs trainer.pde_weight > 0, got 0.0"),
])
def test_bad_finetune_settings_are_refused_in_one_line(kw, msg):
    with pytest.raises(ConfigError, match=msg) as err:
        TrainerConfig(**kw)
    assert "\n" not in str(err.value)
