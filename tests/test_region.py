"""A model knows its region (issue 26): ``in_region`` on the closed box it was trained on,
``predict_doa`` calling no state outside it stable (or raising, or extrapolating on request),
the certified level as the default, and the confusion counts / statistical certificate
counting outside states as unstable."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
import torch

import zubov_exp as zx
from tests.test_certify import _Cubic  # x' = -x + x^3: the DOA of 0 is (-1, 1)
from zubov_exp.metrics.regression import verdict_confusion
from zubov_exp.models import NetworkConfig, ZubovModel, ZubovNet, load_model, save_model
from zubov_exp.models.composite import CompositeModel, save_composite
from zubov_exp.models.io import CERTIFICATE_SUFFIX, DEFAULT_LEVEL, attach_certificate, certificate_path
from zubov_exp.paths import REPO_ROOT

LOW, HIGH = np.array([-3.0, 0.5]), np.array([1.0, 2.5])  # an off-centre 2-D box
WIDTH = HIGH - LOW
NAMES = ["x1", "x2"]


def _const_net(value: float, output: str = "linear", seed: int = 0) -> ZubovNet:
    """A small net whose output is ``value`` everywhere (zero output weights), so that a
    verdict depends on the region alone; hidden weights random (``seed``)."""
    torch.manual_seed(seed)
    net = ZubovNet(2, NetworkConfig(name="t", depth=2, width=8, output=output), LOW, HIGH)
    with torch.no_grad():
        net.out.weight.zero_()
        net.out.bias.fill_(float(np.log(value / (1 - value))) if output == "sigmoid" else value)
    return net


def _single(value: float = 0.3) -> ZubovModel:
    return ZubovModel(_const_net(value), LOW, HIGH, state_names=NAMES, system="box", alpha=0.1,
                      M=10.0)


def _composite(value: float = 0.3) -> CompositeModel:
    clf = ZubovModel(_const_net(0.01, "sigmoid", seed=1), LOW, HIGH, state_names=NAMES,
                     system="box", alpha=0.1, M=10.0)  # p = 0.01 < theta: the regressor's V
    return CompositeModel(clf, _single(value), theta=0.5)


KINDS = {"single": _single, "composite": _composite}


def _probe_points():
    """(points, expected in_region, label) on every corner and face of the box: on it, just
    inside and just outside by 1e-9 of the side, and far outside (one side's width)."""
    mid = 0.5 * (LOW + HIGH)
    where = []  # (point on the boundary, outward direction per state: -1, 0, +1)
    for sx in (-1, 1):
        for sy in (-1, 1):
            where.append((np.where([sx < 0, sy < 0], LOW, HIGH), np.array([sx, sy]), "corner"))
    for j in range(2):
        for s in (-1, 1):
            p, d = mid.copy(), np.zeros(2)
            p[j], d[j] = (LOW if s < 0 else HIGH)[j], s
            where.append((p, d, f"face x{j + 1}{'-' if s < 0 else '+'}"))
    pts, expect, labels = [], [], []
    for p, d, name in where:
        for step, inside, tag in ((0.0, True, "on"), (-1e-9, True, "just inside"),
                                  (1e-9, False, "just outside"), (1.0, False, "far outside")):
            pts.append(p + step * d * WIDTH)
            expect.append(inside)
            labels.append(f"{name} {tag}")
    # a corner computed with a rounding error (one ulp out) still counts as on the box
    pts.append(np.nextafter(HIGH, np.inf))
    expect.append(True)
    labels.append("corner one ulp out")
    return np.array(pts), np.array(expect), labels


@pytest.mark.parametrize("dtype", ["float64", "float32"])
@pytest.mark.parametrize("kind", list(KINDS))
def test_in_region_and_verdicts_on_corners_and_faces(kind, dtype):
    model = KINDS[kind]().astype(dtype)
    assert model.dtype == dtype
    x, expect, labels = _probe_points()
    got = model.in_region(x)
    wrong = [lab for lab, g, e in zip(labels, got, expect) if g != e]
    assert not wrong, wrong
    V = model(x)
    assert np.all(V < DEFAULT_LEVEL)  # everywhere "stable" by value: the region decides
    np.testing.assert_array_equal(model.predict_doa(x), expect)
    np.testing.assert_array_equal(model.predict_doa(x, outside="unstable"), expect)
    np.testing.assert_array_equal(model.predict_doa(x, outside="extrapolate"), np.ones(len(x), bool))
    # model(x) still extrapolates: the same value inside and outside
    np.testing.assert_allclose(V, 0.3, atol=1e-6)
    with pytest.raises(ValueError) as err:
        model.predict_doa(x, outside="raise")
    msg = str(err.value)
    first = int(np.nonzero(~expect)[0][0])
    assert "\n" not in msg
    assert f"{int((~expect).sum())} of {len(x)} states lie outside" in msg
    assert f"row {first}," in msg
    np.testing.assert_array_equal(model.predict_doa(x[expect], outside="raise"),
                                  np.ones(expect.sum(), bool))
    assert model.in_region(x[0]).shape == (1,)  # one state (dim,) -> (1,)


def test_composite_region_is_the_intersection():
    clf = ZubovModel(_const_net(0.01, "sigmoid"), [-4.0, 0.5], [1.0, 2.0], state_names=NAMES)
    model = CompositeModel(clf, _single(), theta=0.5)
    np.testing.assert_array_equal(model.region_low, [-3.0, 0.5])
    np.testing.assert_array_equal(model.region_high, [1.0, 2.0])
    assert model.in_region(np.array([[-3.5, 1.0], [0.0, 2.2], [0.0, 1.0]])).tolist() == [
        False, False, True]


@pytest.mark.parametrize("bad", ["nan", "", None, "clip"])
def test_bad_outside_policy_names_the_choices(bad):
    with pytest.raises(ValueError, match=r"outside must be one of \['unstable', 'raise', "
                                         r"'extrapolate'\], got"):
        _single().predict_doa(np.zeros(2), outside=bad)


@pytest.mark.parametrize("bad", [0.0, 1.5, -1, True, "0.9"])
def test_bad_level_is_one_line(bad):
    with pytest.raises(ValueError, match=r"level must lie in \(0, 1\], got"):
        _composite().predict_doa(np.zeros(2), level=bad)


# ---- certificates -------------------------------------------------------------------------

def _saved(kind, tmp_path, value=0.3):
    folder = tmp_path / kind
    if kind == "single":
        save_model(_single(value), folder)
    else:
        save_composite(_composite(value), folder)
    return folder


@pytest.mark.parametrize("kind", list(KINDS))
def test_attached_certificate_sets_the_default_level(kind, tmp_path):
    folder = _saved(kind, tmp_path)  # V = 0.3 everywhere
    x = np.array([[0.0, 1.0], [0.5, 2.0]])
    assert load_model(folder).verdict_level() == (DEFAULT_LEVEL, "default")
    assert load_model(folder).predict_doa(x).all()
    path = attach_certificate(folder, {"kind": "formal", "level": 0.25})
    assert path == tmp_path / f"{kind}{CERTIFICATE_SUFFIX}" == certificate_path(folder)
    assert not (folder / path.name).exists()  # beside the folder, not inside it
    model = load_model(folder)
    assert model.verdict_level() == (0.25, "certified")
    assert model.certificate["kind"] == "formal" and model.certificate["path"] == str(path)
    assert not model.predict_doa(x).any()  # 0.3 >= 0.25: unstable at the certified level
    assert model.predict_doa(x, level=0.99).all()  # a given level wins
    assert model.verdict_level(0.99) == (0.99, "given")
    assert load_model(folder, dtype="float32").verdict_level() == (0.25, "certified")
    assert certificate_path(f"{folder}/") == path


def test_certificate_of_other_weights_is_ignored_with_a_warning(tmp_path):
    folder = _saved("composite", tmp_path)
    attach_certificate(folder, {"kind": "statistical", "level": 0.25})
    _saved("composite", tmp_path, value=0.4)  # "retrained": other weights, same folder
    with pytest.warns(UserWarning, match="certifies other weights"):
        model = load_model(folder)
    assert model.certificate is None and model.verdict_level() == (DEFAULT_LEVEL, "default")


def test_certificate_without_a_level_is_not_attached(tmp_path):
    folder = _saved("single", tmp_path)
    with pytest.raises(ValueError, match="no level to attach"):
        attach_certificate(folder, {"kind": "statistical", "level": None})
    assert not certificate_path(folder).exists()


VDP = REPO_ROOT / "models" / "vdp"


@pytest.mark.skipif(not certificate_path(VDP).is_file(), reason="models/vdp has no certificate")
def test_models_vdp_uses_its_formal_level():
    cert = json.loads((REPO_ROOT / "paper_figures/metrics/vdp/certificate.json").read_text())
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the attached certificate matches the weights
        model = load_model(VDP)
    level, why = model.verdict_level()
    assert why == "certified" and model.certificate["kind"] == "formal"
    assert level == pytest.approx(cert["level"], rel=1e-12)
    g = np.linspace(-3, 3, 121)
    x = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    V = model(x)
    between = (V >= level) & (V < 0.99)
    assert between.any()
    np.testing.assert_array_equal(model.predict_doa(x), V < level)
    np.testing.assert_array_equal(model.predict_doa(x, level=0.99), V < 0.99)


# ---- confusion counts and the statistical certificate ---------------------------------------

def test_verdict_confusion_calls_outside_states_unstable():
    pred = np.array([0.1, 0.1, 0.1, 0.995, 0.1])
    true = np.array([0.2, 1.0, 0.3, 1.0, 1.0])
    inside = np.array([True, True, False, True, False])
    c = verdict_confusion(pred, true, 0.99, in_region=inside)
    # row 2 (stable, outside) -> fn; row 4 (unstable, outside) -> tn
    assert (c["tp"], c["fp"], c["fn"], c["tn"], c["n_outside_region"]) == (1, 1, 1, 2, 2)
    assert "n_outside_region" not in verdict_confusion(pred, true, 0.99)
    with pytest.raises(ValueError, match="in_region must be a bool array of shape"):
        verdict_confusion(pred, true, 0.99, in_region=[1, 0, 1, 1, 1])


class _SmallRegionModel:
    """V_NN = |x| / 4 (so it would call |x| < 3.96 stable), trained on [-1.5, 1.5] only."""

    dim, M, alpha = 1, 200.0, 0.1

    def __call__(self, x):
        return np.abs(np.asarray(x)[:, 0]) / 4

    def in_region(self, x):
        return np.abs(np.asarray(x)[:, 0]) <= 1.5


def test_statistical_certificate_counts_outside_samples_as_unstable():
    from zubov_exp.certify import certify_statistical
    from zubov_exp.samplers import sample_box

    system, model = _Cubic(), _SmallRegionModel()
    cert = certify_statistical(model, system, 1500, epsilon=0.01, seed=5,
                               labels=lambda x: np.abs(x[:, 0]) >= 1)
    x = sample_box(system.region, 1500, kind="uniform", seed=5)
    outside = np.abs(x[:, 0]) > 1.5
    assert cert.n_outside_region == int(outside.sum()) > 0
    assert cert.verdict["n_outside_region"] == cert.n_outside_region
    # no sample outside the region is below the level, nor called stable
    assert cert.n_below == int(((np.abs(x[:, 0]) / 4 <= cert.level) & ~outside).sum())
    called = (np.abs(x[:, 0]) / 4 < DEFAULT_LEVEL) & ~outside
    assert cert.verdict["fp"] == int((called & (np.abs(x[:, 0]) >= 1)).sum())
    assert cert.verdict["tp"] + cert.verdict["fp"] == int(called.sum())


def test_evaluate_split_counts_outside_states_as_unstable():
    """The evaluate stage's confusion counts: a validation state outside the model's region
    (a stable trajectory may leave the box) is a false unstable verdict, and counted."""
    from zubov_exp.app.learning import evaluate_split
    from zubov_exp.point_kinds import PointKind

    x = np.array([[0.0, 1.0], [-2.0, 2.0], [0.0, 3.0], [2.0, 1.0], [0.5, 0.5]])
    data = {"x": x, "V": np.array([0.2, 1.0, 0.4, 0.5, 1.0]),
            "kind": np.array([PointKind.SAMPLE, PointKind.SAMPLE, PointKind.STABLE_TRAJ,
                              PointKind.STABLE_TRAJ, PointKind.SAMPLE], dtype=np.int8)}
    for model in (_single(), _composite()):  # V_NN = 0.3 everywhere: stable by value
        out, pred = evaluate_split(model, data, 0.99)
        np.testing.assert_allclose(pred, 0.3, atol=1e-9)
        assert out["verdict_n_outside_region"] == 2  # rows 2 and 3
        assert (out["verdict_tp"], out["verdict_fn"], out["verdict_fp"], out["verdict_tn"]) == (
            1, 2, 2, 0)


@pytest.mark.skipif(not (VDP / "composite.json").is_file(), reason="models/vdp not exported")
def test_certify_attach_writes_the_certificate_beside_the_model(tmp_path, capsys):
    """``python -m zubov_exp.certify ... --attach``: the certificate (with the fingerprint in
    both files) beside the folder, and load_model's default level is then its level."""
    import shutil

    from zubov_exp.certify.__main__ import main

    folder = tmp_path / "vdp"
    shutil.copytree(VDP, folder)
    out = tmp_path / "cert.json"
    assert main(["--model", str(folder), "--system", "vdp", "--kind", "statistical",
                 "--n", "600", "--epsilon", "0.05", "--out", str(out), "--attach"]) == 0
    written, attached = (json.loads(p.read_text()) for p in (out, certificate_path(folder)))
    assert written == attached and len(written["model_sha256"]) == 64
    model = load_model(folder)
    assert model.verdict_level() == (written["level"], "certified")
    assert model.certificate["kind"] == "statistical"
    assert "attached to" in capsys.readouterr().err


# --- angle inputs: the region in the network's own coordinates ------------------------------

A_LOW, A_HIGH = np.array([-1.5, -1.0, -1.5, -1.0, -1.5, 0.5]), np.array([1.5, 1.0, 1.5, 1.0, 1.5, 2.5])
A_NAMES = ["w1", "d1", "w2", "d2", "w3", "d3"]  # angles at 1, 3, 5; d3 the reference


def _angle_model(inp: str) -> ZubovModel:
    torch.manual_seed(0)
    cfg = NetworkConfig(name="t", depth=1, width=4, input=inp, angle_indices=[1, 3, 5])
    return ZubovModel(ZubovNet(6, cfg, A_LOW, A_HIGH), A_LOW, A_HIGH, state_names=A_NAMES,
                      system="grid", alpha=0.1, M=10.0)


@pytest.mark.parametrize("inp", ["angle_diff", "angle_trig"])
def test_a_common_angle_shift_stays_in_the_region(inp):
    """A power system's states that differ by a shift of every angle are one state to a net
    on angle differences (the line of equilibria): far outside the raw box, still inside."""
    model = _angle_model(inp)
    x = 0.5 * (A_LOW + A_HIGH)
    shifted = x.copy()
    shifted[[1, 3, 5]] += 40.0
    assert model.in_region(np.vstack([x, shifted])).tolist() == [True, True]
    fast = x.copy()
    fast[2] = A_HIGH[2] + 0.1  # a speed outside its range is outside, whatever the angles
    assert model.in_region(fast).tolist() == [False]
    with pytest.raises(ValueError, match=r"row 0, w2 = 1\.6 not in \[-1\.5, 1\.5\]"):
        model.predict_doa(fast, outside="raise")


def test_an_angle_difference_counts_modulo_2_pi_only_for_trig_inputs():
    x = 0.5 * (A_LOW + A_HIGH)
    x[1] += 2 * np.pi  # d1 - d3 moved by a full turn: sin and cos unchanged
    assert _angle_model("angle_trig").in_region(x).tolist() == [True]
    assert _angle_model("angle_diff").in_region(x).tolist() == [False]
    x[1] = A_LOW[1] - A_HIGH[5] - 0.01  # just below the smallest difference R holds
    for inp in ("angle_diff", "angle_trig"):
        with pytest.raises(ValueError, match=r"d1 - d3 = .* not in \[-3\.5, 0\.5\]"):
            _angle_model(inp).predict_doa(x, outside="raise")


def test_ne39_stable_trajectories_mostly_stay_in_the_noslip_models_region():
    """The shipped no-slip NE39 model (angle_trig inputs): states along stable trajectories
    drift along the line of equilibria and leave the raw box R, not the model's region."""
    from scipy.integrate import solve_ivp

    from zubov_exp.samplers import sample_box

    model = load_model(REPO_ROOT / "models" / "ne39_noslip")
    system = zx.load_system("ne39")
    starts = sample_box(system.region, 6, seed=3)
    pts = np.vstack([solve_ivp(lambda t, y: system.f(y[None])[0], (0.0, 20.0), x0,
                               method="DOP853", t_eval=[5.0, 10.0, 20.0], rtol=1e-8).y.T
                     for x0 in starts])
    raw = np.all((pts >= model.region_low) & (pts <= model.region_high), axis=1)
    assert raw.mean() < 0.5 < model.in_region(pts).mean()
