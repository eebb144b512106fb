"""V_NN inference (issue 13, item 3): the one-pass evaluation gives the old path's values in
float64, float32 stays within its rounding-error estimate, and bad dtypes are one-line errors.

The reference here is the code ``model(x)`` ran before the one-pass evaluation, written out:
per network, ``net(batch)`` on batches of 65,536 rows with the boolean-mask feature map, and for
the composite ``np.where(classifier(x) > theta, 1, np.clip(regressor(x), 0, 1))`` from two
such calls. Every shipped stage's metrics come from that path. The two paths call the BLAS
with other shapes, so on some CPUs they round differently: they must agree within the suite's
tolerance policy (``tests/numerics.py``: 64 ulp(1.0)) with identical verdicts away from the
level, not bit for bit. Calls of one path (a saved and loaded model, a cast done twice) still
compare exactly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from tests.numerics import VNN_ULPS, assert_close_ulps, assert_same_verdicts, near
from zubov_exp import load_system
from zubov_exp.models import load_model
from zubov_exp.models.io import DEFAULT_BATCH, DEFAULT_BLOCK, evaluate_nets
from zubov_exp.paths import REPO_ROOT
from zubov_exp.samplers import sample_box

MODELS = REPO_ROOT / "models"
OLD_BATCH = 65536  # the batch size of the old path


def _need(name: str) -> Path:
    folder = MODELS / name
    if not folder.is_dir():
        pytest.skip(f"no model at {folder}")
    return folder


@pytest.fixture(scope="module")
def ne39():
    return load_model(_need("ne39"))


@pytest.fixture(scope="module")
def vdp():
    return load_model(_need("vdp"))


@pytest.fixture(scope="module")
def vdp_regressor():
    """A single-network model: the regressor half of the vdp composite (a ZubovModel, loaded
    from its own folder as any single net is)."""
    return load_model(_need("vdp") / "regressor")


@pytest.fixture
def threads(request):
    before = torch.get_num_threads()
    torch.set_num_threads(request.param)
    yield request.param
    torch.set_num_threads(before)


# --- the old path, verbatim ----------------------------------------------------------------

def _old_features(net, x):
    x = x.to(net.center.dtype)
    z = x[:, net.keep]
    if net.ref_index >= 0:
        z = z - torch.where(net.is_angle, x[:, net.ref_index: net.ref_index + 1], 0.0)
    z = (z - net.center) / net.halfwidth
    if net.trig:
        d = x[:, net.keep][:, net.is_angle] - x[:, net.ref_index: net.ref_index + 1]
        z = torch.cat([z[:, ~net.is_angle], torch.sin(d), torch.cos(d)], dim=1)
    return z


_OLD_ACTIVATIONS = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "silu": torch.nn.SiLU,
                    "gelu": torch.nn.GELU, "softplus": torch.nn.Softplus}  # the net's act module


def _old_forward(net, x):
    z = _old_features(net, x)
    h = z.to(net.out.weight.dtype)
    act = _OLD_ACTIVATIONS[net.cfg.activation]()
    for k, layer in enumerate(net.hidden):
        a = act(layer(h))
        h = h + a if (net.cfg.residual and k > 0) else a
    v = net.out(h).squeeze(-1).to(z.dtype)
    if net.cfg.output == "sigmoid":
        v = torch.sigmoid(v)
    elif net.cfg.output == "clamp":
        v = v + (v.clamp(0.0, 1.0) - v).detach()
    return v


def _old_net_call(net, arr, batch_size=OLD_BATCH):
    out = np.empty(arr.shape[0], dtype=np.float64)
    with torch.no_grad():
        for s in range(0, arr.shape[0], batch_size):
            xb = torch.as_tensor(arr[s:s + batch_size])
            out[s:s + batch_size] = _old_forward(net, xb).numpy()
    return out


def _old_call(model, x, batch_size=OLD_BATCH):
    return _old_net_call(model.net, model.check_states(x), batch_size)


def _old_composite(model, x, batch_size=OLD_BATCH):
    v = np.clip(_old_call(model.regressor, x, batch_size), 0.0, 1.0)
    return np.where(_old_call(model.classifier, x, batch_size) > model.theta, 1.0, v)


def _old(model, x, batch_size=OLD_BATCH):
    if hasattr(model, "classifier"):
        return _old_composite(model, x, batch_size)
    return _old_call(model, x, batch_size)


# --- float64: the old path's values within the tolerance policy ------------------------------

# with one thread (blocks of 8,192 rows): 12,000 rows, one batch in 2 blocks; 8,194, one batch
# whose naive 8,192-row blocks would leave 2 rows (MKL's GEMM may round 1-3 rows other than the
# same rows in a longer call); 5,000, one block. With two threads, whole batches.
SIZES = [(12_000, 0), (8_194, 1), (5_000, 2)]


MODEL_CASES = {"ne39": "ne39", "vdp": "vdp", "vdp_regressor": "vdp"}  # fixture: system


def assert_like_old(model, x, V, ref, batch_size=OLD_BATCH, what=""):
    """``V`` = the old path's ``ref`` within VNN_ULPS, except where a composite's classifier
    score lies within the tolerance of theta (there V may jump between clip(r) and 1)."""
    keep = np.ones(len(ref), dtype=bool)
    if hasattr(model, "classifier"):
        keep = ~near(_old_call(model.classifier, x, batch_size), model.theta)
    assert_close_ulps(V[keep], ref[keep], what=what)


@pytest.mark.parametrize("threads", [1, 2], indirect=True)
@pytest.mark.parametrize("name", list(MODEL_CASES))
def test_default_path_matches_the_old_per_network_path(name, threads, request):
    model = request.getfixturevalue(name)
    assert model.dtype == "float64" and DEFAULT_BATCH == OLD_BATCH
    region = load_system(MODEL_CASES[name]).region
    for n, seed in SIZES:
        x = sample_box(region, n, seed=seed)
        ref = _old(model, x)
        V = model(x)
        assert V.dtype == np.float64 and V.shape == (n,)
        assert_like_old(model, x, V, ref, what=f"{name} n={n}")
        assert_same_verdicts(model.predict_doa(x, level=0.99), ref < 0.99, ref, 0.99,
                             what=f"{name} n={n}")  # level: models/vdp has a certified one
        if hasattr(model, "classifier"):
            # the pieces too: the score (a sigmoid, whose last len mod 16 entries per call
            # use the scalar libm) and the raw regressor value, from one pass
            p, r = model.parts(x)
            assert_close_ulps(p, _old_call(model.classifier, x), what="classifier score")
            assert_close_ulps(r, _old_call(model.regressor, x), what="regressor value")
            assert np.array_equal(model.unstable_score(x), p)  # one path: exact
    assert_like_old(model, x[3:4], model(x[3]), _old(model, x[3]), what="one state")


@pytest.mark.parametrize("name", list(MODEL_CASES))
def test_batches_and_blocks_as_the_old_path_with_that_batch_size(name, request):
    """Smaller batches and blocks, odd sizes: the old path's values at that batch size within
    the tolerance policy, whatever the block size."""
    model = request.getfixturevalue(name)
    x = sample_box(load_system(MODEL_CASES[name]).region, 3_003, seed=3)
    composite = hasattr(model, "classifier")
    nets = [model.classifier.net, model.regressor.net] if composite else [model.net]
    for batch in (1_000, 1_001, 4_096):
        ref = [_old_net_call(net, x, batch) for net in nets]
        for block in (7, 250, 999, DEFAULT_BLOCK):
            got = evaluate_nets(nets, x, batch, block)
            for g, r in zip(got, ref):
                assert_close_ulps(g, r, what=f"batch {batch}, block {block}")
        assert_like_old(model, x, model(x, batch_size=batch), _old(model, x, batch), batch,
                        what=f"batch {batch}")


# --- float32 -------------------------------------------------------------------------------

U32 = 2.0 ** -24  # float32 unit roundoff


#: what float32 may cost: a hundredth of the smallest validation RMSE of a shipped model
#: (models/vdp, 1.0e-3, paper_figures/metrics/vdp/evaluate.json), so that float32 moves no
#: accuracy number a user reads. An a priori rounding estimate with the weights' gains taken
#: as 1 (sqrt(K) u per layer) held for the ne39 nets (2-5x above the measured error) but not
#: for vdp's 4 x 64 nets, whose layers' spectral norms are 3-8 (measured 4.4e-6 against an
#: estimate of 2.0e-6); the worst-case estimate with those norms (up to 3e4) says nothing.
FLOAT32_BUDGET = 1e-5


def _float32_case(model, x, level=0.99):
    m32 = model.astype("float32")
    V64, V32 = model(x), m32(x)
    assert V32.dtype == np.float64
    if hasattr(model, "classifier"):
        p64, r64 = model.parts(x)
        p32, r32 = m32.parts(x)
        assert np.abs(p32 - p64).max() <= FLOAT32_BUDGET
        assert np.abs(r32 - r64).max() <= FLOAT32_BUDGET
        # the classifier's verdict may change only within the budget of theta
        flip = (p64 > model.theta) != (p32 > model.theta)
        assert np.all(np.abs(p64[flip] - model.theta) <= FLOAT32_BUDGET)
    else:
        flip = np.zeros(len(x), dtype=bool)
    dv = np.abs(V32 - V64)[~flip]
    assert dv.max() <= FLOAT32_BUDGET, dv.max()
    changed = model.predict_doa(x, level=level) != m32.predict_doa(x, level=level)
    assert np.all(flip[changed] | (np.abs(V64[changed] - level) <= FLOAT32_BUDGET))
    return dv.max()


@pytest.mark.parametrize("name", list(MODEL_CASES))
def test_float32_within_its_budget_and_verdicts_only_near_the_level(name, request):
    model = request.getfixturevalue(name)
    x = sample_box(load_system(MODEL_CASES[name]).region, 6_000, seed=0)
    assert _float32_case(model, x) > 0  # float32 really ran (else the check is empty)
    if hasattr(model, "classifier"):
        _float32_case(model, x, level=model.theta)


def _trajectory_states(system, n_traj: int, seed: int) -> np.ndarray:
    """States like a validation set's: uniform starts in R and points along their
    trajectories (scipy DOP853), which crowd near the equilibrium."""
    from scipy.integrate import solve_ivp

    starts = sample_box(system.region, n_traj, seed=seed)
    out = [starts]
    for x0 in starts:
        sol = solve_ivp(lambda t, y: system.f(y[None])[0], (0.0, 20.0), x0, method="DOP853",
                        t_eval=np.linspace(0.5, 20.0, 40), rtol=1e-8, atol=1e-10)
        out.append(sol.y.T)
    return np.vstack(out)


def test_float32_on_ne39_trajectory_states(ne39):
    x = _trajectory_states(load_system("ne39"), 12, seed=6)
    assert len(x) > 12 * 20
    assert _float32_case(ne39, x) > 0


def test_float32_casts_only_the_weights_and_round_trips(vdp_regressor, tmp_path):
    from zubov_exp.models import save_model

    vdp = vdp_regressor
    m32 = vdp.astype("float32")
    assert vdp.dtype == "float64" and m32.dtype == "float32" and m32.network.dtype == "float32"
    net = m32.net
    assert all(p.dtype == torch.float32 for p in net.parameters())
    assert net.center.dtype == net.halfwidth.dtype == torch.float64  # normalisation in float64
    x = sample_box(load_system("vdp").region, 500, seed=4)
    assert_close_ulps(vdp(x), _old(vdp, x), what="the original, untouched")
    assert np.abs(m32(x) - vdp(x)).max() > VNN_ULPS * 2.0 ** -52  # float32 really ran
    again = load_model(save_model(m32, tmp_path / "m32"))
    assert again.dtype == "float32" and np.array_equal(again(x), m32(x))
    folder = MODELS / "vdp" / "regressor"
    assert np.array_equal(load_model(folder, dtype="float32")(x), m32(x))
    assert np.array_equal(load_model(folder, dtype="float64")(x), vdp(x))


def test_composite_float32(ne39):
    m32 = load_model(MODELS / "ne39", dtype="float32")
    assert m32.dtype == "float32" and ne39.dtype == "float64" and m32.theta == ne39.theta
    x = sample_box(load_system("ne39").region, 300, seed=5)
    assert np.array_equal(m32(x), ne39.astype("float32")(x))


@pytest.mark.parametrize("bad", ["float16", "half", "Float32", torch.float32, None, 32])
def test_bad_dtype_is_one_line_naming_value_and_choices(bad, vdp):
    with pytest.raises(ValueError) as exc:
        vdp.astype(bad)
    msg = str(exc.value)
    assert "\n" not in msg and repr(bad) in msg and "['float64', 'float32']" in msg, msg
    if bad is not None:  # None is load_model's "as saved"
        for folder in ("vdp", "ne39"):
            with pytest.raises(ValueError, match=r"dtype must be one of \['float64', 'float32'\]"):
                load_model(MODELS / folder, dtype=bad)


@pytest.mark.parametrize("bad", [0, -5, 2.5, True, "100"])
def test_bad_batch_size(bad, vdp):
    with pytest.raises(ValueError, match="batch_size must be an integer >= 1"):
        vdp(np.zeros((3, 2)), batch_size=bad)


@pytest.mark.parametrize("inp", ["state", "angle_diff", "angle_trig"])
@pytest.mark.parametrize("activation, residual, output", [
    ("tanh", False, "linear"), ("relu", True, "sigmoid"), ("silu", False, "clamp"),
    ("gelu", True, "linear"), ("softplus", False, "sigmoid")])
def test_every_architecture_matches_the_old_path(inp, activation, residual, output):
    """The feature map's gathers (``index_select``; ``angle_trig`` normalising only the
    features it keeps) and the layers called as functions, not modules, give the old path's
    values (tolerance policy) for every activation, output and input kind, also for one
    state and small batches (those the CCT search sends)."""
    from zubov_exp.models.config import NetworkConfig
    from zubov_exp.models.network import ZubovNet

    torch.manual_seed(0)
    dim = 6
    cfg = NetworkConfig(depth=3, width=16, activation=activation, residual=residual,
                        output=output, input=inp,
                        angle_indices=None if inp == "state" else [1, 3, 5])
    low, high = -np.arange(1.0, dim + 1), np.arange(2.0, dim + 2)
    net = ZubovNet(dim, cfg, low, high).eval()
    x = np.random.default_rng(1).uniform(low - 1, high + 1, (3_001, dim))
    for n in (1, 7, 60, 3_001):
        got, ref = evaluate_nets([net], x[:n])[0], _old_net_call(net, x[:n])
        assert_close_ulps(got, ref, what=f"{inp} {activation} n={n}")
