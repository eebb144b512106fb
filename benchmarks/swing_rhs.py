"""One right-hand side of the swing equations in the numba hook (Algorithm 1's kernel), us
per call on one thread, against the per-machine form (one dependent chain of sums per
machine, the hook's only form before issue 25's second round), run in the same process.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/swing_rhs.py [ne39 wecc npcc]
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/swing_rhs.py --kernel 300 wecc

Prints, per grid and stability notion, the best of 7 runs of 50,000 calls of each form, the
ratio, and whether both give the same bits (they must: the sums keep their order). With
``--kernel N``: Algorithm 1 (the kernel, project defaults, paper settings M 250, alpha 0.08,
t_max 2,000) on N uniform states of R with each form as the kernel's right-hand side, the
two runs alternated twice, CPU seconds of the best, and whether V and the steps are equal.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from numba import njit

import zubov_exp as zx
from zubov_exp.systems.swing_numba import OMEGA0


@njit(cache=True, fastmath=False)
def _chains(y, E, Pm, c, Dn, K, out, cs):  # pragma: no cover - compiled
    m = E.size
    for i in range(m):
        d = y[2 * i + 1]
        cs[i] = np.cos(d)
        cs[m + i] = np.sin(d)
    for i in range(m):
        u = 0.0
        v = 0.0
        for k in range(m):
            ce = cs[k] * E[k]
            se = cs[m + k] * E[k]
            u += ce * K[k, i] + se * K[m + k, i]
            v += ce * K[k, m + i] + se * K[m + k, m + i]
        pe = E[i] * (cs[m + i] * u + cs[i] * v)
        dw = y[2 * i] - OMEGA0
        out[2 * i] = c[i] * (Pm[i] - Dn[i] * dw - pe)
        out[2 * i + 1] = dw


@njit(cache=True, fastmath=False)
def _resync_chains(y, p, out, work):  # pragma: no cover - compiled
    E, Pm, c, Dn, K = p[0], p[1], p[2], p[3], p[4]
    _chains(y, E, Pm, c, Dn, K, out, work)
    n = 2 * E.size
    s = 0.0
    for j in range(n):
        s += out[j] * out[j]
    out[n] = s / 1000.0


@njit(cache=True, fastmath=False)
def _no_slip_chains(y, p, out, work):  # pragma: no cover - compiled
    E, Pm, c, Dn, K, JT, xe = p[0], p[1], p[2], p[3], p[4], p[5], p[6]
    _chains(y, E, Pm, c, Dn, K, out, work)
    n = 2 * E.size
    s = 0.0
    for j in range(n):
        acc = 0.0
        for q in range(n):
            acc += (y[q] - xe[q]) * JT[q, j]
        s += acc * acc
    out[n] = s / 1000.0


@njit
def _loop(fn, y, p, out, work, n):  # pragma: no cover - compiled
    s = 0.0
    for _ in range(n):
        y[0] += 1e-12
        fn(y, p, out, work)
        s += out[-1]
    return s


def kernel_runs(grids: list[str], n: int) -> None:
    from zubov_exp.samplers import sample_box
    from zubov_exp.solvers.kernel import integrate_kernel
    from zubov_exp.solvers.result import ZubovParams
    from zubov_exp.systems.base import NumbaRhs

    params = ZubovParams(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
    for name in grids:
        s = zx.load_system(name)
        hook = s.numba_rhs()
        old = NumbaRhs(fn=_resync_chains, params=hook.params, work=hook.work)
        x = sample_box(s.region, n, seed=11)
        integrate_kernel(s, x[:2], params, hook=old)  # compile both
        integrate_kernel(s, x[:2], params, hook=hook)
        cpu, res = {}, {}
        for _ in range(2):
            for label, h in (("chains", old), ("hook", hook)):
                t = time.process_time()
                res[label] = integrate_kernel(s, x, params, hook=h)
                cpu[label] = min(cpu.get(label, np.inf), time.process_time() - t)
        steps = res["hook"].n_steps.mean()
        print(f"{name}: {n} states, {steps:.0f} steps per sample; kernel CPU with per-machine "
              f"chains {cpu['chains']:.2f} s, with the hook {cpu['hook']:.2f} s, ratio "
              f"{cpu['chains'] / cpu['hook']:.2f}x; V equal {np.array_equal(res['chains'].V, res['hook'].V)}, "
              f"steps equal {np.array_equal(res['chains'].n_steps, res['hook'].n_steps)}")


def main(grids: list[str]) -> None:
    rng = np.random.default_rng(1)
    for name in grids:
        for stab in ("resync", "no_slip"):
            s = zx.load_system(name, stability=stab)
            hook = s.numba_rhs()
            base = _resync_chains if stab == "resync" else _no_slip_chains
            y = np.concatenate([s.equilibrium + 0.05 * rng.normal(size=s.dim), [0.0]])
            o1, o2, work = np.empty(s.dim + 1), np.empty(s.dim + 1), np.empty(hook.work)
            base(y, hook.params, o1, work)
            hook.fn(y, hook.params, o2, work)
            same = np.array_equal(o1, o2)
            best = {}
            for _ in range(7):
                for label, fn in (("chains", base), ("hook", hook.fn)):
                    _loop(fn, y.copy(), hook.params, o1, work, 10)
                    t = time.perf_counter()
                    _loop(fn, y.copy(), hook.params, o1, work, 50_000)
                    best[label] = min(best.get(label, np.inf), (time.perf_counter() - t) / 5e4)
            print(f"{name:5s} {stab:8s} machines {s.dim // 2:3d}: per-machine chains "
                  f"{best['chains'] * 1e6:.3f} us, hook {best['hook'] * 1e6:.3f} us, ratio "
                  f"{best['chains'] / best['hook']:.2f}x, same bits {same}")


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--kernel"]:
        kernel_runs(args[2:] or ["wecc"], int(args[1]))
    else:
        main(args or ["ne39", "wecc", "npcc"])
