"""Algorithm 2's data sets (:mod:`zubov_exp.data.datasets`): their file names, how a split's
parts are read back together, and the model's region box."""

from __future__ import annotations

import json

import numpy as np
import pytest

from zubov_exp.data.datasets import ROW_KEYS, DataSets, label_options
from zubov_exp.data.shards import save_atomic
from zubov_exp.point_kinds import PointKind
from zubov_exp.systems.base import Box

#: Regression guard, hard-coded on purpose: the file names of these configs as the code
#: computed them before the data-set identity moved from app/learning.py to data/datasets.py.
#: File names are a stored contract (the committed DVC outputs refer to them), so a change of
#: what enters the hash must show up here. Change these only together with the data sets.
#: The solver is pinned to the one they were labelled with (the app's default is auto since):
#: a different solver setting gives other names, which the test below checks.
STORED_NAMES = {
    ("vdp", ("solver=batched",)): {
        "train": "vdp-train-88719f107418.npz", "train_base": "vdp-train-88719f107418.npz",
        "val": "vdp-val-e4791e43ab2b.npz", "val_base": "vdp-val-e4791e43ab2b.npz"},
    ("vdp", ("solver=batched", "data.boundary_pairs=20", "data.calib=true")): {
        "train": "vdp-train-7919571a9835.npz", "train_base": "vdp-train-88719f107418.npz",
        "val": "vdp-val-e4791e43ab2b.npz", "val_base": "vdp-val-e4791e43ab2b.npz",
        "calib": "vdp-calib-52d29a18b9fb.npz", "calib_base": "vdp-calib-52d29a18b9fb.npz"},
    # renamed once when System.describe() began rounding computed floats (key_floats): the
    # old names hashed NE39's Pm bit for bit, which the CPU's BLAS kernel changes
    ("ne39_transient", ("solver=batched",)): {
        "train": "ne39-train-f91e409c99d3.npz", "train_base": "ne39-train-80b454b34d70.npz",
        "train_fo": "ne39-train-fault_on-b6f56525278f.npz",
        "val": "ne39-val-602d96792fcd.npz", "val_base": "ne39-val-602d96792fcd.npz",
        "val_fo": "ne39-val-fault_on-bb3bbf932bc9.npz",
        "calib": "ne39-calib-bfad2ea824ba.npz", "calib_base": "ne39-calib-bfad2ea824ba.npz",
        "calib_fo": "ne39-calib-fault_on-1b8c2c7f5cd0.npz"},
}


def _datasets(app_cfg, experiment, *overrides) -> DataSets:
    from zubov_exp.app.context import Context
    from zubov_exp.app.datasets import datasets_of
    from zubov_exp.config import validate
    from zubov_exp.systems.registry import build_system

    cfg = app_cfg("tracking.enabled=false", *overrides, experiment=experiment)
    return datasets_of(Context(validate(cfg), build_system(cfg.system)))


@pytest.mark.parametrize("experiment, overrides", list(STORED_NAMES), ids=str)
def test_file_names_are_the_stored_ones(app_cfg, experiment, overrides):
    datasets = _datasets(app_cfg, experiment, *overrides)
    names = {}
    for split in datasets.data.splits():
        names[split] = datasets.path(split).name
        names[f"{split}_base"] = datasets.path(split, base=True).name
        if datasets.data.fault_on is not None:
            names[f"{split}_fo"] = datasets.fault_on_path(split).name
    assert names == STORED_NAMES[(experiment, overrides)]


def test_the_hash_ignores_the_batch_size_not_the_tolerance(app_cfg):
    """``label_options`` leaves out ``alpha`` (its value enters as ``alpha``) and the batch
    size (neither changes a label); any other solver setting renames the file."""
    base = STORED_NAMES[("vdp", ("solver=batched",))]["train"]
    assert _datasets(app_cfg, "vdp", "solver=batched", "solver.batch_size=7").path("train").name == base
    assert _datasets(app_cfg, "vdp", "solver=batched", "solver.rtol=1e-5").path("train").name != base
    assert _datasets(app_cfg, "vdp").path("train").name != base  # the default engine relabels
    assert label_options({"alpha": 0.1, "batch_size": 8, "M": 200.0}) == {"M": 200.0}


def test_keys_ignore_the_last_digits_of_computed_floats():
    """A grid's computed floats (Pm, E, the equilibrium) enter data-set keys rounded to
    KEY_DIGITS = 9 significant digits: a change of a few ulps, what another CPU's BLAS gives
    (1e-15 relative on NE39's Pm), keeps the key; a change in the 8th digit changes it."""
    import copy
    import json

    from zubov_exp import load_system
    from zubov_exp.systems.base import key_floats

    ne39 = load_system("ne39")
    assert key_floats([0.0, -3.0, 0.1, 2.499999999999847]) == [0.0, -3.0, 0.1, 2.5]
    assert key_floats(np.float64(1.0 / 3.0)) == 0.333333333
    base = json.dumps(ne39.describe(), sort_keys=True)
    for scale, same in ((1.0 + 4e-16, True), (1.0 - 8e-16, True), (1.0 + 1e-7, False)):
        other = copy.copy(ne39)
        other.Pm = ne39.Pm * scale
        assert (json.dumps(other.describe(), sort_keys=True) == base) is same, scale


@pytest.mark.slow  # four fresh interpreters building NE39: ~40 s
def test_data_set_keys_are_the_same_with_every_blas_kernel():
    """OpenBLAS picks its kernels by CPU; OPENBLAS_CORETYPE forces another CPU's, which moves
    the last digits of NE39's Pm (checked here, so that the test keeps meaning something).
    The data-set keys of NE39 and of a post-fault NE39 must not move with them."""
    import os
    import subprocess
    import sys

    code = ("import json, zubov_exp as zx\n"
            "from zubov_exp.data.shards import config_key\n"
            "from zubov_exp.transient.postfault import post_fault_system\n"
            "s = zx.load_system('ne39')\n"
            "print(json.dumps([repr(float(s.Pm[1])), config_key(s.describe()),\n"
            "                  config_key(post_fault_system(s, (16, 17)).describe())]))\n")
    seen = []
    for core in ("", "Haswell", "Sandybridge", "Prescott"):
        env = {**os.environ, "OPENBLAS_CORETYPE": core}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True).stdout
        seen.append(json.loads(out.strip().splitlines()[-1]))
    assert len({pm for pm, _, _ in seen}) > 1, seen  # the kernels do differ in Pm's last digits
    assert len({(a, b) for _, a, b in seen}) == 1, seen


def test_the_calibration_split_can_be_larger_than_validation(app_cfg):
    """``data.n_traj_calib`` sizes the calibration split alone (ne39_noslip: 60,000 against
    6,000 for validation); unset, it is ``n_traj``; below 1, a ConfigError naming the key."""
    from zubov_exp.config import ConfigError

    d = _datasets(app_cfg, "vdp", "data.calib=true", "data.n_traj_calib=50")
    sizes = {split: d.split_options(split)["n_traj"] for split in ("train", "val", "calib")}
    assert sizes["calib"] == 50 and sizes["val"] == d.data.n_traj != 50
    plain = _datasets(app_cfg, "vdp", "data.calib=true")
    assert plain.split_options("calib")["n_traj"] == plain.data.n_traj
    assert d.path("calib") != plain.path("calib") and d.path("val") == plain.path("val")
    with pytest.raises(ConfigError, match="data.n_traj_calib must be >= 1, got 0"):
        _datasets(app_cfg, "vdp", "data.calib=true", "data.n_traj_calib=0")


def _rows(n: int, dim: int, offset: float) -> dict:
    return {"x": np.full((n, dim), offset), "V": np.linspace(0, 1, n), "kind": np.zeros(n, np.int8),
            "traj": np.arange(n), "t": np.zeros(n), "status": np.zeros(n, np.int8)}


def test_load_puts_the_box_rows_before_the_fault_on_rows(app_cfg, tmp_path):
    datasets = _datasets(app_cfg, "ne39_transient", f"paths.outputs={tmp_path}")
    dim = datasets.system.dim
    box, part = _rows(3, dim, 0.0), {**_rows(2, dim, 1.0), "bus": np.array([31, 16])}
    save_atomic(datasets.path("val"), box)
    save_atomic(datasets.fault_on_path("val"), part)
    both = datasets.load("val")
    assert sorted(both) == sorted(ROW_KEYS)  # the keys every part has
    np.testing.assert_array_equal(both["x"], np.concatenate([box["x"], part["x"]]))
    np.testing.assert_array_equal(datasets.load("val", "fault_on")["bus"], part["bus"])
    np.testing.assert_array_equal(datasets.load("val", "box")["V"], box["V"])


def test_load_without_a_fault_on_part_is_empty_and_names_bad_parts(app_cfg, tmp_path):
    datasets = _datasets(app_cfg, "vdp", f"paths.outputs={tmp_path}")
    empty = datasets.load("val", "fault_on")  # no data.fault_on: nothing to read
    assert empty["x"].shape == (0, 2) and all(len(empty[k]) == 0 for k in ROW_KEYS)
    with pytest.raises(FileNotFoundError, match="run the 'generate' stage first"):
        datasets.load("val")
    with pytest.raises(ValueError, match="part must be 'all', 'box' or 'fault_on', got 'rows'"):
        datasets.load("val", "rows")


def test_region_grows_to_the_samples_only_with_fault_on(vdp):
    box = Box([-1.0, -1.0], [1.0, 1.0])
    train = {"x": np.array([[3.0, 0.0], [0.0, -2.0], [9.0, 9.0]]),
             "kind": np.array([PointKind.SAMPLE, PointKind.SAMPLE, PointKind.STABLE_TRAJ])}

    class Data:
        fault_on = None

    low, high = DataSets(Data(), vdp, box, 0.1, {}, None).region(train)
    np.testing.assert_array_equal(low, box.low)
    np.testing.assert_array_equal(high, box.high)
    Data.fault_on = object()
    low, high = DataSets(Data(), vdp, box, 0.1, {}, None).region(train)
    np.testing.assert_array_equal(low, [-1.0, -2.0])  # the trajectory point (9, 9) not counted
    np.testing.assert_array_equal(high, [3.0, 1.0])
