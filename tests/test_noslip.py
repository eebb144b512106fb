"""NE39's ``no_slip`` stability notion: Algorithm 1 against an independent time-domain check.

The reference integrates the plain swing equations (written out here as the double sum of
the paper's equation, not through the package's vectorised ``f``) with scipy's DOP853 at
rtol = atol = 1e-10 over a fixed horizon and classifies each run by the transient-stability
criterion: *unstable* once some angle measured from the inertia-weighted centre of angle
(COI) has drifted more than 2 pi from its equilibrium value (a continuous terminal event),
*stable* if it ends near the same equilibrium in unwrapped angles, *undecided* otherwise.
"""

import numpy as np
import pytest
import torch
from scipy.integrate import solve_ivp

from zubov_exp import Status, load_system, zubov_values
from zubov_exp.samplers import sample_box
from zubov_exp.systems.ne39 import OMEGA0, angle_drift, coi_angle, coi_relative, pole_slipped

KW = dict(M=250.0, alpha=0.08, delta_I=1e-6)
#: Machine 1 kicked by 22 rad/s from the equilibrium: it slips one pole against the rest
#: within 1 s and resynchronises one turn ahead (found by a scan of kicks; checked below).
KICK_MACHINE, KICK = 0, 22.0


@pytest.fixture(scope="module")
def resync():
    return load_system("ne39")


@pytest.fixture(scope="module")
def no_slip():
    return load_system("ne39", stability="no_slip")


def swing_rhs_loop(s):
    """dx/dt of the classical swing equations, term by term (independent of ``s.f``)."""
    E, G, B, H, D, Pm = s.E, s.G, s.B, s.H, s.D, s.Pm
    EE = E[:, None] * E[None, :]

    def rhs(_t, x):
        w, d = x[0::2], x[1::2]
        dij = d[:, None] - d[None, :]
        Pe = (EE * (G * np.cos(dij) + B * np.sin(dij))).sum(1)
        out = np.empty_like(x)
        out[0::2] = OMEGA0 / (2 * H) * (Pm - D * (w - OMEGA0) / OMEGA0 - Pe)
        out[1::2] = w - OMEGA0
        return out

    return rhs


def time_domain(s, x0, horizon=30.0):
    """``("unstable" | "stable" | "undecided", final state)`` by the COI criterion."""
    H, d0 = s.H, s.equilibrium[1::2]

    def slip(_t, x):
        return 2 * np.pi - np.abs(coi_relative(x[1::2], H) - coi_relative(d0, H)).max()

    slip.terminal = True
    sol = solve_ivp(swing_rhs_loop(s), (0.0, horizon), x0, method="DOP853", rtol=1e-10,
                    atol=1e-10, events=slip)
    assert sol.status >= 0, sol.message
    x = sol.y[:, -1]
    if sol.status == 1:
        return "unstable", x
    near = np.abs(x[0::2] - OMEGA0).max() < 1e-2 and np.abs(angle_drift(x, H, d0)).max() < 1e-2
    return ("stable" if near else "undecided"), x


def kicked(s):
    x0 = s.equilibrium.copy()
    x0[2 * KICK_MACHINE] += KICK
    return x0


def compare_verdicts(system, n, seed):
    x0 = np.vstack([kicked(system), sample_box(system.region, n, seed=seed)])
    res = zubov_values(system, x0, **KW)
    td = [time_domain(system, x)[0] for x in x0]
    counts = {}
    for verdict, st in zip(td, res.status):
        key = (verdict, Status(st).name)
        counts[key] = counts.get(key, 0) + 1
    print(f"no_slip, the kicked state and {n} samples of R (seed {seed}), time domain (30 s) "
          f"vs Algorithm 1: {dict(sorted(counts.items()))}")
    stable_td = np.array([v == "stable" for v in td])
    unstable_td = np.array([v == "unstable" for v in td])
    assert (res.status[stable_td] == Status.CONVERGED).all()
    assert (res.status[unstable_td] == Status.POLE_SLIP).all()
    assert stable_td.sum() >= n // 2 and unstable_td.sum() >= 1  # both kinds present
    return counts


def test_no_slip_verdicts_agree_with_time_domain(no_slip):
    compare_verdicts(no_slip, 12, seed=101)


@pytest.mark.slow
def test_no_slip_verdicts_agree_with_time_domain_240(no_slip):
    counts = compare_verdicts(no_slip, 240, seed=202)
    undecided = sum(c for (v, _), c in counts.items() if v == "undecided")
    assert undecided <= 0.1 * 240


def test_slip_and_resync_converges_under_resync_only(resync, no_slip):
    x0 = kicked(resync)
    # independent check that this state does slip a pole and resynchronise one turn away
    verdict, _ = time_domain(resync, x0, horizon=3.0)
    assert verdict == "unstable"
    sol = solve_ivp(swing_rhs_loop(resync), (0.0, 40.0), x0, method="DOP853", rtol=1e-10,
                    atol=1e-10)
    xT = sol.y[:, -1]
    drift = angle_drift(xT, resync.H, resync.delta0)
    w1 = resync.H[KICK_MACHINE] / resync.H.sum()
    assert np.abs(xT[0::2] - OMEGA0).max() < 1e-4
    assert abs(drift[KICK_MACHINE] - 2 * np.pi * (1 - w1)) < 1e-3  # one turn ahead
    assert np.abs(np.delete(drift, KICK_MACHINE) + 2 * np.pi * w1).max() < 1e-3

    r = zubov_values(resync, x0[None], **KW)
    n = zubov_values(no_slip, x0[None], **KW)
    assert r.status[0] == Status.CONVERGED and r.V[0] < 0.99
    assert n.status[0] == Status.POLE_SLIP and n.V[0] == 1.0 and np.isinf(n.I[0])
    assert n.t_final[0] < 3.0


def test_scipy_solver_agrees_with_batched(no_slip):
    x0 = np.vstack([kicked(no_slip), sample_box(no_slip.region, 4, seed=7)])
    fast = zubov_values(no_slip, x0, **KW)
    ref = zubov_values(no_slip, x0, solver="scipy", rtol=1e-10, atol=1e-10, **KW)
    print("no_slip statuses, batched:", fast.status.tolist(), "scipy:", ref.status.tolist())
    np.testing.assert_array_equal(fast.status, ref.status)
    assert (ref.status == Status.POLE_SLIP).any() and (ref.status == Status.CONVERGED).any()
    ok = ref.converged
    np.testing.assert_allclose(fast.V[ok], ref.V[ok], rtol=0, atol=1e-5)
    slip = ref.status == Status.POLE_SLIP
    # the slip is seen at the end of the accepted step that holds it (scipy finds the root)
    assert np.all(fast.t_final[slip] >= ref.t_final[slip] - 1e-6)
    assert np.all(fast.t_final[slip] <= ref.t_final[slip] + 0.1)


def test_W_no_slip_zero_only_on_the_equilibrium_line(resync, no_slip):
    xe = no_slip.equilibrium
    shift = np.zeros(20)
    shift[1::2] = 1.0
    line = xe + np.array([-3.0, 0.5, 7.0])[:, None] * shift
    np.testing.assert_allclose(no_slip.W(line), 0.0, atol=1e-18)
    copy = xe.copy()
    copy[1] += 2 * np.pi  # machine 1 one turn ahead: an equilibrium, but not the one
    assert np.abs(resync.f(copy[None])).max() < 1e-9
    assert resync.W(copy[None])[0] < 1e-18 and no_slip.W(copy[None])[0] > 1.0
    rng = np.random.default_rng(0)
    e = rng.standard_normal((200, 20))
    e -= (e[:, 1::2].mean(1))[:, None] * shift  # no component along the line
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    for eps in (1e-1, 1e-3):
        assert (no_slip.W(xe + eps * e) > 0).all()
    # equals the paper's W to second order at the line (same delta_I and M scale there)
    eps = 1e-5
    ratio = no_slip.W(xe + eps * e) / resync.W(xe + eps * e)
    np.testing.assert_allclose(ratio, 1.0, rtol=1e-3)
    # numpy and torch agree, f is the same in both notions
    x = sample_box(no_slip.region, 30, seed=4)
    np.testing.assert_allclose(no_slip.W(torch.as_tensor(x)).numpy(), no_slip.W(x), rtol=1e-12)
    F, W = no_slip.f_and_W(x)
    np.testing.assert_array_equal(F, resync.f(x))
    np.testing.assert_array_equal(W, no_slip.W(x))


def test_coi_helpers_numpy_and_torch(no_slip):
    H, d0 = no_slip.H, no_slip.delta0
    x = sample_box(no_slip.region, 50, seed=9)
    x[:5, 1::2] += np.array([7.0, 0.0, -7.0, 3.0, 6.0])[:, None] * (np.arange(10) == 2)
    d = x[:, 1::2]
    np.testing.assert_allclose(coi_angle(d, H), d @ H / H.sum(), rtol=1e-14)
    np.testing.assert_allclose(coi_relative(d, H) @ H, 0.0, atol=1e-10)
    drift = angle_drift(x, H, d0)
    np.testing.assert_allclose(angle_drift(x + 5.0 * np.tile([0, 1], 10), H, d0), drift, atol=1e-12)
    expect = np.abs(drift).max(1) > 2 * np.pi
    assert expect[:5].any() and not expect[5:].any()
    np.testing.assert_array_equal(pole_slipped(x, H, d0), expect)
    np.testing.assert_array_equal(pole_slipped(torch.as_tensor(x), H, d0).numpy(), expect)
    rule = no_slip.unstable_event()
    np.testing.assert_array_equal(rule(x), expect)
    np.testing.assert_array_equal(rule(torch.as_tensor(x)).numpy(), expect)


def test_options_describe_and_status_codes(resync, no_slip):
    assert resync.unstable_event() is None and load_system("vdp").unstable_event() is None
    assert resync.describe() == load_system("ne39", stability="resync").describe()
    assert "stability" not in resync.describe()  # default keeps every data-set key
    assert no_slip.describe()["stability"] == "no_slip"
    assert load_system("ne39_paper", stability="no_slip").stability == "no_slip"
    assert [s.value for s in Status] == [0, 1, 2, 3, 4, 5] and Status.POLE_SLIP == 5
    with pytest.raises(ValueError, match=r"^ne39: unknown stability notion 'slip'; expected one "
                                         r"of \['resync', 'no_slip'\]$"):
        load_system("ne39", stability="slip")


def test_status_counts_in_summary(no_slip):
    x0 = np.vstack([kicked(no_slip), sample_box(no_slip.region, 7, seed=7)])
    res = zubov_values(no_slip, x0, **KW)
    s = res.summary()
    assert s["n_pole_slip"] == int((res.status == Status.POLE_SLIP).sum()) >= 1
    assert sum(s[f"n_{st.name.lower()}"] for st in Status) == len(x0)
    assert np.all(res.V[res.status == Status.POLE_SLIP] == 1.0)


def test_command_line_option_reaches_the_system(app_cfg):
    from zubov_exp.systems.registry import build_system

    cfg = app_cfg("system.stability=no_slip", experiment="ne39_ivalues")
    assert build_system(cfg.system).unstable_event() is not None
    assert build_system(app_cfg(experiment="ne39_ivalues").system).stability == "resync"
    with pytest.raises(ValueError, match=r"unknown stability notion 'bogus'; expected one of "
                                         r"\['resync', 'no_slip'\]"):
        build_system(app_cfg("system.stability=bogus", experiment="ne39_ivalues").system)
