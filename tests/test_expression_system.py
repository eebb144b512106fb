"""A system from its equations (issue 24, section 1): a YAML file anywhere on disk, parsed by
sympy through a whitelist (never eval'd), the batched f / W / Jacobian, parameter overrides,
the Hydra app on a user's config folder, one-line errors, and what the formal certificate
needs (interval extension, Arb f, quadratic Lyapunov region)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

import zubov_exp as zx
from tests.conftest import app_command_line
from zubov_exp.paths import REPO_ROOT
from zubov_exp.systems import ExpressionSystem

VDP3 = {
    "_target_": "zubov_exp.systems.ExpressionSystem",
    "states": ["x1", "x2"],
    "params": {"mu": 3.0},
    "f": ["-x2", "x1 - mu*(1 - x1**2)*x2"],
    "equilibrium": [0.0, 0.0],
    "region": {"low": [-3.0, -6.0], "high": [3.0, 6.0]},
    "W": "quadratic",
}
# the format, verbatim
VDP3_TEXT = """\
_target_: zubov_exp.systems.ExpressionSystem
states: [x1, x2]
params: {mu: 3.0}
f: ["-x2", "x1 - mu*(1 - x1**2)*x2"]
equilibrium: [0.0, 0.0]
region: {low: [-3.0, -6.0], high: [3.0, 6.0]}
W: quadratic        # |x - x_e|^2; or an expression in the states
"""


def _write(path: Path, spec: dict | str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(spec if isinstance(spec, str) else yaml.safe_dump(spec))
    return path


def _spec(**changes) -> dict:
    out = {k: v for k, v in VDP3.items() if k != "_target_"}
    out.update(changes)
    return out


# ---- building, overrides, equality with the hand-written vdp -------------------------------

def test_yaml_file_anywhere_builds_with_overrides(tmp_path):
    path = _write(tmp_path / "somewhere" / "mine.yaml", VDP3_TEXT)
    system = zx.load_system(str(path))
    assert isinstance(system, ExpressionSystem) and system.name == "mine"  # the file's stem
    assert system.params == {"mu": 3.0} and system.dim == 2
    assert np.allclose(system.region.low, [-3, -6]) and np.allclose(system.region.high, [3, 6])
    x = np.array([[0.5, -1.0]])
    expect = [1.0, 0.5 - 3.0 * (1 - 0.25) * -1.0]
    assert np.allclose(system.f(x)[0], expect, rtol=1e-15)
    # a parameter by its name, or the whole params mapping; a Path works as well as a str
    assert zx.load_system(path, mu=2.0).params == {"mu": 2.0}
    two = zx.load_system(str(path), params={"mu": 2.0})
    assert np.allclose(two.f(x)[0], [1.0, 0.5 + 2.0 * 0.75], rtol=1e-15)
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['nu'\].*'mu'"):
        zx.load_system(str(path), nu=2.0)
    with pytest.raises(ValueError, match=r"system file .*nowhere.yaml' not found"):
        zx.load_system(str(tmp_path / "nowhere.yaml"))


def test_expression_vdp_equals_the_builtin_vdp():
    """mu = 1 from equations against systems/vdp.py: f on random states (numpy and torch, to
    1e-15) and Algorithm 1's V with the same solver settings (to 1e-9)."""
    from zubov_exp.solvers import zubov_values

    builtin = zx.load_system("vdp")
    mine = ExpressionSystem(**_spec(params={"mu": 1.0}, region={"low": [-3, -3], "high": [3, 3]}))
    x = np.random.default_rng(0).uniform(-3, 3, (1000, 2))
    assert np.abs(mine.f(x) - builtin.f(x)).max() <= 1e-15 * np.abs(builtin.f(x)).max()
    xt = torch.as_tensor(x)
    ft = mine.f(xt)
    assert isinstance(ft, torch.Tensor) and ft.dtype == torch.float64
    assert (ft - builtin.f(xt)).abs().max().item() <= 1e-15 * np.abs(builtin.f(x)).max()
    assert np.allclose(mine.W(x), builtin.W(x), rtol=1e-15)
    x0 = x[:24]
    a = zubov_values(builtin, x0, M=200.0, alpha=0.1)
    b = zubov_values(mine, x0, M=200.0, alpha=0.1)
    assert 0 < a.converged.sum() < len(x0)  # both kinds of sample
    assert np.abs(a.V - b.V).max() <= 1e-9


def test_jacobian_W_expression_pickling_and_constants():
    system = ExpressionSystem(
        states=["q", "p"], params={"k": 2.0},
        f=["p", "-k*sin(q) - p + 0*q"], equilibrium=[0.0, 0.0],
        region={"low": [-1, -1], "high": [1, 1]}, W="q**2 + 2*p**2")
    x = np.random.default_rng(1).uniform(-1, 1, (50, 2))
    J = system.jacobian(x)
    # central differences of f, independent of sympy
    h = 1e-6
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        fd = (system.f(x + e) - system.f(x - e)) / (2 * h)
        assert np.allclose(J[:, :, j], fd, atol=1e-8)
    assert np.allclose(system.A, [[0, 1], [-2, -1]], atol=1e-15)
    assert np.allclose(system.W(x), x[:, 0] ** 2 + 2 * x[:, 1] ** 2, rtol=1e-15)
    assert torch.allclose(system.W(torch.as_tensor(x)), torch.as_tensor(system.W(x)))
    # a constant column broadcasts; pickling (Dask workers) rebuilds from the equations
    const = ExpressionSystem(states=["a"], f=["-a + 0*a + sin(0)"], equilibrium=[0.0],
                             region={"low": [-1], "high": [1]})
    assert const.f(np.zeros((3, 1))).shape == (3, 1)
    import pickle

    again = pickle.loads(pickle.dumps(system))
    assert np.array_equal(again.f(x), system.f(x)) and again.describe() == system.describe()


def test_shipped_equation_systems_build_at_a_stable_equilibrium():
    for name, low, high in (("two_machine", [-2, -3], [3, 1.5]), ("vdp_mu3", [-3, -6], [3, 6])):
        system = zx.load_system(name)
        assert isinstance(system, ExpressionSystem) and system.name == name
        assert np.allclose(system.region.low, low) and np.allclose(system.region.high, high)
        assert np.abs(system.f(system.equilibrium[None])).max() < 1e-12
        assert np.linalg.eigvals(system.A).real.max() < 0
    tm = zx.load_system("two_machine")
    x = np.random.default_rng(2).uniform(-2, 1.5, (100, 2))
    expect = np.stack([x[:, 1], -0.5 * x[:, 1] - (np.sin(x[:, 0] + np.pi / 3) - np.sin(np.pi / 3))], 1)
    assert np.allclose(tm.f(x), expect, rtol=1e-14, atol=1e-15)


# ---- bad input: one line naming the culprit, nothing run ------------------------------------

BAD = [
    (dict(f=["-x2", "x1 - nu*x2"]), r"f\[1\] = 'x1 - nu\*x2': unknown symbol 'nu'; expected one "
                                      r"of states \[x1, x2\]; parameters \[mu\]"),
    (dict(f=["-x2"]), r"f has 1 expression\(s\) but there are 2 states \['x1', 'x2'\]"),
    (dict(params={}), r"f\[1\] = .*unknown symbol 'mu'.*a parameter must be given a value"),
    (dict(params={"mu": None}), r"parameter 'mu' has no value"),
    (dict(equilibrium=[1.0, 0.0]), r"equilibrium \[1.0, 0.0\] is not an equilibrium: \|f\(x_e\)\| "
                                   r"= 1 > 1e-08 \(f\(x_e\) = \[-0.0, 1.0\]\)"),
    (dict(region={"low": [1.0, -6.0], "high": [3.0, 6.0]}),
     r"region low=\[1.0, -6.0\] high=\[3.0, 6.0\] does not contain the equilibrium \[0.0, 0.0\] "
     r"\(coordinate 0: 0 not in \[1, 3\]\)"),
    (dict(f=["-x2", "x1 - mu*(1 - x1**2*x2"]), r"f\[1\] = .* does not parse: '\(' was never closed"),
    (dict(f=["-x2", {"a": 1}]), r"f\[1\] must be an expression \(a string\), got a dict"),
    (dict(f=["-x2", "x1 ^ 2"]), r"'\^' \(use \*\* for powers\) is not allowed"),
    (dict(f=["-x2", "x1.real"]), r"attribute access '.real' is not allowed"),
    (dict(f=["-x2", "x1[0]"]), r"a subscript is not allowed"),
    (dict(f=["-x2", "(lambda: 1)()"]), r"a lambda is not allowed"),
    (dict(f=["-x2", "[x1 for x1 in x2]"]), r"a comprehension is not allowed"),
    (dict(f=["-x2", "'x1'"]), r"the constant 'x1' \(str; only numbers are allowed\) is not allowed"),
    (dict(f=["-x2", "eval('1')"]), r"the function 'eval' is not allowed"),
    (dict(f=["-x2", "sin(x1, x2)"]), r"sin\(\) with 2 arguments \(it takes one\)"),
    (dict(f=["-x2", "x1/0"]), r"infinite or undefined"),
    (dict(f=["-x2", "x1**9**9**9"]), r"exponent .* is not allowed"),
    (dict(f=["-x2", "log(-1) + x1"]), r"complex-valued"),
    (dict(W="x1**2 + 1"), r"W = 'x1\*\*2 \+ 1' must vanish at the equilibrium; W\(x_e\) = 1"),
    (dict(W="x1**2 - x2**2"), r"W = .* must be >= 0 on the region"),
    (dict(states=["x1", "sin"]), r"state name 'sin' is a function or constant name"),
]


@pytest.mark.parametrize("changes, msg", BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_bad_input_is_one_line_naming_the_culprit(changes, msg):
    with pytest.raises(ValueError, match=msg) as err:
        ExpressionSystem(**_spec(**changes))
    assert "\n" not in str(err.value)


def test_a_code_payload_is_refused_and_not_run(tmp_path):
    """``__import__('os').system(...)`` (and friends) in f or W: refused, the file the payload
    would create does not appear, by the API and from a YAML file."""
    marker = tmp_path / "pwned"
    payloads = [f"__import__('os').system('touch {marker}')",
                f"x1 + __import__('os').system('touch {marker}')",
                "().__class__.__base__.__subclasses__()",
                f"open('{marker}', 'w')"]
    for p in payloads:
        with pytest.raises(ValueError, match="is not allowed"):
            ExpressionSystem(**_spec(f=["-x2", p]))
        with pytest.raises(ValueError, match="is not allowed"):
            ExpressionSystem(**_spec(W=p))
        path = _write(tmp_path / "evil.yaml", dict(VDP3, f=["-x2", p]))
        with pytest.raises(ValueError, match="is not allowed"):
            zx.load_system(str(path))
    assert not marker.exists()


def _cli(*args, cwd=REPO_ROOT):
    env = dict(os.environ, HYDRA_FULL_ERROR="0", OMP_NUM_THREADS="1")
    env.pop("ZUBOV_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "zubov_exp", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


def _evil_conf(tmp_path):
    marker = tmp_path / "pwned"
    _write(tmp_path / "conf" / "system" / "evil.yaml",
           dict(VDP3, f=["-x2", f"__import__('os').system('touch {marker}')"]))
    args = ["--config-dir", str(tmp_path / "conf"), "system=evil", "+experiment=vdp",
            f"paths.outputs={tmp_path}/out", f"paths.figures={tmp_path}/fig",
            "tracking.enabled=false"]
    return marker, args


def _assert_one_line_nothing_run(stderr, marker, tmp_path):
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert lines[0].startswith("zubov_exp: error: system 'evil': f[1] = ")
    assert "attribute access '.system' is not allowed" in lines[0]
    assert not marker.exists() and not (tmp_path / "fig").exists()
    # only Hydra's own record of the run (its .hydra/ folder and log) exists, no results
    written = [q for q in (tmp_path / "out").rglob("*") if q.is_file()]
    assert all("hydra" in q.relative_to(tmp_path / "out").parts for q in written), written


def test_cli_bad_system_file_in_process(tmp_path, monkeypatch, capsys):
    """``python -m zubov_exp --config-dir ...`` run in this process (the subprocess twin below
    is slow): exit 2, one line naming the culprit, no results written."""
    from zubov_exp.__main__ import main

    marker, args = _evil_conf(tmp_path)
    with app_command_line(monkeypatch, args), pytest.raises(SystemExit) as exit_:
        main()
    assert exit_.value.code == 2
    _assert_one_line_nothing_run(capsys.readouterr().err, marker, tmp_path)


@pytest.mark.slow  # a fresh interpreter: ~10 s on the 2 busy cores
def test_cli_bad_system_file_is_one_line_exit_2_writing_no_results(tmp_path):
    marker, args = _evil_conf(tmp_path)
    p = _cli(*args)
    assert p.returncode == 2, p.stderr
    _assert_one_line_nothing_run(p.stderr, marker, tmp_path)




# ---- the Hydra app on a user's config folder -----------------------------------------------

def _compose(tmp_path, conf: Path, *overrides):
    from hydra import compose, initialize_config_dir

    from zubov_exp.paths import CONF_DIR

    base = ["+experiment=vdp", f"hydra.searchpath=[file://{conf}]", "system=mine",
            f"paths.figures={tmp_path}/figures", f"paths.outputs={tmp_path}/outputs",
            "tracking.enabled=false", "progress=false"]
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=base + list(overrides))


def test_app_takes_a_system_from_a_user_config_folder(tmp_path):
    """``hydra.searchpath`` (the in-process twin of ``--config-dir``) finds ``system/mine.yaml``
    in the user's folder; ``system.params.mu`` overrides a parameter; Algorithm 1 runs on it."""
    from zubov_exp.app import run
    from zubov_exp.systems.registry import build_system

    conf = tmp_path / "my_conf"
    _write(conf / "system" / "mine.yaml", VDP3_TEXT)
    cfg = _compose(tmp_path, conf, "system.params.mu=2.0", "stages=[ivalues]", "sampler.n=30")
    system = build_system(cfg.system)
    assert isinstance(system, ExpressionSystem) and system.params == {"mu": 2.0}
    out = run(cfg)["ivalues"]
    assert out["n_samples"] == 30 and 0 < out["stable_fraction"] < 1


@pytest.mark.slow  # ~30 s on the 2 cores: make test-slow
def test_acceptance_user_yaml_through_load_system_app_and_statistical_certificate(tmp_path):
    """The issue's acceptance test: a system YAML written into a temporary folder, run through
    load_system, the Hydra app's generate / train / evaluate (``--config-dir``, tiny sizes) and
    the statistical certificate at the smallest n for epsilon = 1 % (n_needed(0.01) = 299)."""
    from zubov_exp.certify import certify_statistical
    from zubov_exp.certify.statistical import n_needed

    conf = tmp_path / "my_conf"
    path = _write(conf / "system" / "mine.yaml", VDP3_TEXT)
    system = zx.load_system(str(path))
    assert system.name == "mine"
    p = _cli("--config-dir", str(conf), "system=mine", "+experiment=vdp_nn", "+profile=small",
             "name=mine", f"paths.outputs={tmp_path}/out", "tracking.enabled=false",
             "progress=false", "model.kind=regressor", "data.calib=false",
             "data.boundary_pairs=0", "trainer=tiny", "data.n_traj=100", "data.n_traj_train=100",
             "levelcurves.n=21")
    assert p.returncode == 0, p.stderr[-2000:]
    assert list((tmp_path / "out" / "datasets").glob("mine-train-*.npz"))
    model = zx.load_model(tmp_path / "out" / "mine" / "model")
    assert model.system == "mine" and model.dim == 2
    assert (tmp_path / "out" / "paper_figures" / "metrics" / "mine" / "evaluate.json").is_file()
    n = n_needed(0.01)
    assert n == 299
    cert = certify_statistical(model, system, 300)
    assert cert.n == 300 and cert.n_stable > 0
    assert cert.level is None or cert.bound <= 0.01


# ---- what the formal certificate needs -----------------------------------------------------

def _shifted_vdp():
    """vdp (mu = 1) moved to x_e = (1, pi/6): a centre away from 0, given exactly."""
    return ExpressionSystem(
        states=["x1", "x2"], params={"mu": 1.0},
        f=["-(x2 - pi/6)", "(x1 - 1) - mu*(1 - (x1 - 1)**2)*(x2 - pi/6)"],
        equilibrium=[1.0, "pi/6"], region={"low": [-2, -2.5], "high": [4, 3.5]}, name="shifted")


@pytest.mark.parametrize("name", ["two_machine", "vdp_mu3", "shifted"])
def test_interval_extension_and_arb_f_enclose_f(name):
    import flint

    from zubov_exp.certify.fields import ExpressionField, field_for

    system = _shifted_vdp() if name == "shifted" else zx.load_system(name)
    fld = field_for(system)
    assert isinstance(fld, ExpressionField)
    rng = np.random.default_rng(3)
    lo = rng.uniform(system.region.low, system.region.high - 0.3, (200, 2))
    hi = lo + rng.uniform(1e-3, 0.3, (200, 2))
    F = fld.interval(lo, hi)
    for a in np.linspace(0, 1, 5):
        for b in np.linspace(0, 1, 5):
            x = lo + np.array([a, b]) * (hi - lo)
            f = system.f(x)
            assert np.all((F[0] <= f) & (f <= F[1])), (a, b)
    for j in range(0, 200, 20):
        X = [flint.arb(0.5 * (lo[j, d] + hi[j, d]), 0.5 * (hi[j, d] - lo[j, d])) for d in range(2)]
        fa = fld.arb_f(X)
        f = system.f(0.5 * (lo[j:j + 1] + hi[j:j + 1]))[0]
        assert all(float(fa[i].lower()) <= f[i] <= float(fa[i].upper()) for i in range(2))


@pytest.mark.parametrize("name", ["two_machine", "vdp_mu3", "shifted"])
def test_expression_quadratic_region_decreases_on_dense_points(name):
    """d/dt (x - x_e)'P(x - x_e) < 0 on Omega, pointwise with the exact f (independent of the
    bound), and Omega is not degenerate."""
    from zubov_exp.certify.fields import field_for

    system = _shifted_vdp() if name == "shifted" else zx.load_system(name)
    reg = field_for(system).quadratic_region()
    xe = system.equilibrium
    assert np.allclose(reg.center_point, xe, atol=1e-15)
    w, U = np.linalg.eigh(reg.P)
    rng = np.random.default_rng(7)
    u = rng.normal(size=(20000, 2))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    d = (u * np.sqrt(rng.uniform(0, 1, (20000, 1))) * np.sqrt(reg.r / w)) @ U.T
    dq = 2 * np.einsum("ni,ij,nj->n", d, reg.P, system.f(xe + d))
    assert np.all(dq[np.linalg.norm(d, axis=1) > 1e-9] < 0)
    assert reg.r > 1e-3 and reg.proof["hessian_bound_K_upper"] > 0
    inside = reg.contains_boxes(xe[None] + d[:5] * 0.5, xe[None] + d[:5] * 0.5 + 1e-9)
    assert inside.all()
    assert not reg.contains_boxes(xe[None] + 10.0, xe[None] + 10.1).any()


def test_formal_certificate_needs_an_exact_equilibrium():
    from zubov_exp.certify.fields import field_for

    common = dict(states=["x1", "x2"], f=["x2", "-x2 - sin(x1) + 1/2"],
                  region={"low": [-1, -1], "high": [2, 1]})
    approx = ExpressionSystem(equilibrium=[0.5235987755982988, 0.0], **common)  # pi/6, rounded
    with pytest.raises(ValueError, match=r"needs f\(x_e\) = 0 exactly.*give the equilibrium exactly"):
        field_for(approx).quadratic_region()
    exact = ExpressionSystem(equilibrium=["pi/6", 0.0], **common)
    assert field_for(exact).quadratic_region().r > 0
    unstable = ExpressionSystem(states=["x1", "x2"], f=["x2", "x1 - x2"], equilibrium=[0, 0],
                                region={"low": [-1, -1], "high": [1, 1]})
    with pytest.raises(ValueError, match="no quadratic Lyapunov region: the Jacobian at x_e has "
                                         "eigenvalues"):
        field_for(unstable).quadratic_region()


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_formal_certificate_of_an_expression_vdp_lies_in_the_doa():
    """The certificate of test_certify's network fitted to a quadratic Lyapunov function, on
    vdp (mu = 1) from equations: proven, Arb re-check included, and its set lies inside the
    exact limit cycle with V_NN decreasing there (the assertions of the built-in vdp's test)."""
    from test_certify import assert_certified_set_holds_on_grid, fitted_quadratic

    from zubov_exp.certify import certify_formal

    builtin = zx.load_system("vdp")
    mine = ExpressionSystem(**_spec(params={"mu": 1.0}, region={"low": [-3, -3], "high": [3, 3]}))
    model = fitted_quadratic()
    cert = certify_formal(model, mine, min_width=0.02, recheck=True, area_grid=0)
    assert cert.level > cert.c0 > 0 and cert.recheck["n_failed"] == 0
    assert cert.certified_fraction_of_doa is None  # no limit cycle known to the expression system
    assert_certified_set_holds_on_grid(model, model, cert, builtin, n=301, min_inside=100)


def test_builtin_vdp_keeps_its_own_field_and_region():
    """vdp's formal path is untouched: its hand-written field, and the quadratic region its
    shipped certificate was proven with (paper_figures/metrics/vdp/certificate.json)."""
    import json

    from zubov_exp.certify.fields import VanDerPolField, field_for

    fld = field_for(zx.load_system("vdp"))
    assert type(fld) is VanDerPolField
    reg = fld.quadratic_region()
    shipped = json.loads((REPO_ROOT / "paper_figures/metrics/vdp/certificate.json").read_text())
    assert reg.center is None
    assert reg.r == shipped["quadratic_region"]["r"] and reg.P.tolist() == shipped["quadratic_region"]["P"]


# ---- the compiled kernel's right-hand side, generated from the equations (issue 25) ------

def test_generated_rhs_is_f_and_W_and_depends_only_on_the_form():
    """numba_rhs from the equations: f and W of one state equal the batched f_and_W (1e-14),
    an expression W and functions included; parameters and equilibrium are run-time values,
    so two parameter sets share one compiled function; division by zero gives inf, not an
    exception inside the kernel."""
    from zubov_exp.systems.expression import numba_rhs_source

    a = ExpressionSystem(**_spec(params={"mu": 1.0}))
    b = ExpressionSystem(**_spec())
    assert a.numba_rhs().fn is b.numba_rhs().fn and a.numba_rhs().params != b.numba_rhs().params
    two = zx.load_system("two_machine")
    trig = ExpressionSystem(states=["q", "p"], params={"k": 2.0},
                            f=["p", "-k*sin(q) - p + 0.1*tanh(p)*cos(q)**2"],
                            equilibrium=[0.0, 0.0], region={"low": [-1, -1], "high": [1, 1]},
                            W="q**2 + 2*p**2 + abs(q*p)")
    x = np.random.default_rng(3).uniform(-2, 2, (40, 2))
    for s in (a, b, two, trig):
        hook = s.numba_rhs()
        F, W = s.f_and_W(x)
        out, work = np.empty(3), np.empty(1)
        for k in range(len(x)):
            hook.fn(x[k], hook.params, out, work)
            np.testing.assert_allclose(out[:2], F[k], rtol=1e-14, atol=1e-14)
            np.testing.assert_allclose(out[2], W[k], rtol=1e-14, atol=1e-14)
    assert "params" in numba_rhs_source(b)[0] and "3.0" not in numba_rhs_source(b)[0]
    pole = ExpressionSystem(states=["u"], f=["-u + u**2/(1 - u)"], equilibrium=[0.0],
                            region={"low": [-0.5], "high": [2.0]})
    hook, out = pole.numba_rhs(), np.empty(2)
    hook.fn(np.array([1.0]), hook.params, out, np.empty(1))
    assert np.isinf(out[0]) and out[1] == 1.0


def _two_machine_against_scipy(n: int, seed: int):
    from zubov_exp.samplers import sample_box

    s = zx.load_system("two_machine")
    x0 = sample_box(s.region, n, seed=seed)
    kw = dict(M=200.0, alpha=0.1)
    fast = zx.zubov_values(s, x0, **kw)
    ref = zx.zubov_values(s, x0, **kw, solver="scipy")  # DOP853, rtol = atol = 1e-12
    assert fast.solver.startswith("compiled") and ref.solver.startswith("scipy")
    m = ref.V < 0.99
    assert m.sum() >= n // 5 and (~m).sum() >= n // 5, (m.sum(), n)  # both kinds of state
    assert np.abs(fast.V - ref.V)[m].max() <= 1e-6
    np.testing.assert_array_equal(fast.status, ref.status)


def test_two_machine_kernel_matches_the_dop853_reference_quick():
    """two_machine from conf/system: the default path (the kernel, from the equations) within
    1e-6 of scipy DOP853 at 1e-12 where V < 0.99, identical verdicts (12 states)."""
    _two_machine_against_scipy(12, seed=7)


@pytest.mark.slow
def test_two_machine_kernel_matches_the_dop853_reference():
    """The same bar on 300 uniform states of the region."""
    _two_machine_against_scipy(300, seed=3)


def test_expression_vdp_on_the_kernel_equals_the_builtin_vdp():
    """vdp (mu = 1) from equations and systems/vdp.py both on the kernel (the default path),
    and the expression system on the torch path: V to 1e-9 on states of both kinds."""
    builtin = zx.load_system("vdp")
    mine = ExpressionSystem(**_spec(params={"mu": 1.0}, region={"low": [-3, -3], "high": [3, 3]}))
    x0 = np.random.default_rng(5).uniform(-3, 3, (200, 2))
    a = zx.zubov_values(builtin, x0, M=200.0, alpha=0.1)
    b = zx.zubov_values(mine, x0, M=200.0, alpha=0.1)
    c = zx.zubov_values(mine, x0[:40], M=200.0, alpha=0.1, solver="batched", method="dop853")
    assert a.solver.startswith("compiled") and b.solver.startswith("compiled")
    assert c.solver.startswith("batched")
    assert 20 < a.converged.sum() < len(x0) - 20
    assert np.abs(a.V - b.V).max() <= 1e-9
    assert np.abs(b.V[:40] - c.V).max() <= 1e-9
    np.testing.assert_array_equal(a.status, b.status)


def test_generated_rhs_goes_to_the_cache_folder_named_by_its_source(tmp_path, monkeypatch):
    """ZUBOV_EXP_CACHE sets the folder of the generated sources; the file is named by the hash
    of its source, holds exactly it, and is what the njit function was compiled from."""
    import hashlib

    from zubov_exp.systems.expression import numba_rhs_source

    monkeypatch.setenv("ZUBOV_EXP_CACHE", str(tmp_path))
    s = ExpressionSystem(states=["q"], f=["-q - 0.3125*q**3 + 0.0625*sinh(q)**2"],
                         equilibrium=[0.0], region={"low": [-1], "high": [1]})
    fn = s.numba_rhs().fn
    src = numba_rhs_source(s)[0]
    path = tmp_path / "expression_rhs" / f"rhs_{hashlib.sha1(src.encode()).hexdigest()[:20]}.py"
    assert path.read_text() == src
    assert fn.py_func.__code__.co_filename == str(path)
