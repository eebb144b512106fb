"""Algorithm 1 on Example 1 (van der Pol) against scipy's RK45 per sample, same process.

The paper's 3,000 points (uniform on [-3, 3]^2, seed 0) and 30,000 (seed 0). Baselines:
scipy ``RK45`` per sample at the same tolerances (``n_rk45`` points); its accuracy and ours
are checked against ``DOP853`` at rtol = atol = 1e-12 on a random subset: the bar is
max |dV| <= 1e-6 where V < 0.99 and every stable/unstable verdict identical.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import accuracy, compile_or_skip, record, run_benchmark, timed

from zubov_exp import load_system, zubov_values
from zubov_exp.samplers import sample_box

KW = dict(M=200.0, alpha=0.1, delta_I=1e-6)
LOOSE = dict(rtol=1e-6, atol=1e-9)  # where scipy RK45 meets the accuracy bar
DEFAULTS = dict(rtol=1e-8, atol=1e-10)  # the project's defaults
BAR = 1e-6


@pytest.fixture(scope="module")
def sizes(small):
    return dict(n=(300, 3000), n_rk45=100, n_ref=60) if small else \
        dict(n=(3000, 30000), n_rk45=3000, n_ref=300)


@pytest.fixture(scope="module")
def system():
    return load_system("vdp")


@pytest.fixture(scope="module")
def points(system, sizes):
    return {n: sample_box(system.region, n, seed=0) for n in sizes["n"]}


@pytest.fixture(scope="module")
def ref(system, points, sizes):
    """DOP853 at 1e-12 on a random subset of the smaller point set."""
    x = points[sizes["n"][0]]
    sub = np.sort(np.random.default_rng(1).choice(len(x), size=sizes["n_ref"], replace=False))
    return x[sub], zubov_values(system, x[sub], solver="scipy", method="DOP853",
                                rtol=1e-12, atol=1e-12, **KW)


@pytest.fixture(scope="module")
def rk45(system, points, sizes, ref):
    """scipy RK45 per sample at each tolerance pair: seconds per point, and its accuracy."""
    x = points[sizes["n"][0]][: sizes["n_rk45"]]
    out = {}
    for name, tol in (("loose", LOOSE), ("defaults", DEFAULTS)):
        _, sec = timed(zubov_values, system, x, solver="scipy", method="RK45", **tol, **KW)
        acc = accuracy(zubov_values(system, ref[0], solver="scipy", method="RK45", **tol, **KW),
                       ref[1])
        assert acc["max_dV"] <= BAR and acc["verdicts_agree"], f"RK45 {tol} misses the bar: {acc}"
        out[name] = sec / len(x)
    return out


VARIANTS = {
    "default": dict(),  # solver="auto": the compiled per-sample kernel (issue 25)
    "batched": dict(solver="batched"),
    "compiled": dict(compile=True),
}


@pytest.mark.parametrize("tol", ["loose", "defaults"])
@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("size", [0, 1], ids=["paper_N", "10x_N"])
def test_vdp(benchmark, system, points, sizes, ref, rk45, variant, size, tol):
    n = sizes["n"][size]
    if tol == "defaults" and size == 1:
        pytest.skip("project defaults measured at the paper's N only")
    x = points[n]
    kw = dict(**VARIANTS[variant], **(LOOSE if tol == "loose" else DEFAULTS), **KW)
    info = {}
    if kw.get("compile"):
        info["first_call_s"] = compile_or_skip(lambda: zubov_values(system, x[:64], **kw))
    res, sec = run_benchmark(benchmark, lambda: zubov_values(system, x, **kw),
                             rounds=3 if size == 0 else 1)
    acc = accuracy(zubov_values(system, ref[0], **kw), ref[1])
    t = "rtol 1e-6, atol 1e-9" if tol == "loose" else "rtol 1e-8, atol 1e-10"
    record(benchmark, f"vdp N={n} {variant} {t}", sec / n, rk45[tol],
           f"scipy RK45 per sample, {t}", n=n, stable=float(res.converged.mean()),
           target=(300 if size == 0 else 1000) if tol == "loose" else None, **acc, **info)
    assert acc["max_dV"] <= BAR and acc["verdicts_agree"], acc
