"""A vectorisable sin/cos for the swing right-hand side, against libm's, in Algorithm 1's
kernel: the next lever for NE39's labels, measured here and not yet in the hook.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/swing_trig.py [--n 2000] [--wecc 120] [--check 3000]

Inside the kernel NE39's step is ~92 % right-hand side (an 11th extra evaluation per stage
added 0.445 us per evaluation), and libm's sine and cosine of the ten angles (one ``sincos``
call each after LLVM combines them, ~20 ns) are about half of that. ``sincos`` below is the
same arithmetic written out, branch-free, so that the loop over machines runs in vector
lanes. Prints its error against mpmath at 200 bits (``--check`` angles), then Algorithm 1
(the kernel, project defaults, paper settings) on uniform states of R with the hook as it is
and with the hook's angle loop on ``sincos``, alternated twice in this process: CPU us per
sample-step, the ratio, max |dV| and verdicts that differ.

A first try in the hook itself also tracked ``max |angle|`` in the same loop (to send
angles beyond SINCOS_MAX to libm): WECC then gained 1.10-1.12x instead of this script's
1.4x, so the guard belongs in a loop of its own, or in the kernel's ``x_max`` test.

Why it is not in ``systems/swing_numba.py`` yet: it moves every grid label by round-off
(~1e-13), so each stage that labels a grid must be rerun, ``ne39_noslip`` among them (its
3.8 million labels and the 56-minute classifier training that gave issue 26's false-stable
rate); a model retrained on the new labels would have to meet that rate again.
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import time

import numpy as np
from numba import njit

import zubov_exp as zx
from zubov_exp.samplers import sample_box
from zubov_exp.solvers import kernel
from zubov_exp.solvers.result import ZubovParams
from zubov_exp.systems import swing_numba

# --- sin and cos of the rotor angles, vectorisable --------------------------------------------
# Why not numpy's: libm's sin and cos (one sincos call per angle after LLVM combines them,
# ~20 ns) were half of NE39's right-hand side inside Algorithm 1 (0.2 of ~0.45 us), and a
# call per element keeps the loop over machines scalar. The same arithmetic written out,
# branch-free, lets the compiler run the machines in vector lanes: 3.1x (10 machines) and 4x
# (29) for the angles' trig, NE39's kernel step 1.37x (benchmarks/README.md). Within 1 ulp of
# the exact values (this script's --check, against mpmath), not libm's bits (97 % equal).
#
# The argument is reduced by k = round(x 2/pi) in the Cody-Waite manner, with pi/2 in pieces
# of 33 bits (k * PIO2_1 exact for |k| < 2^20), and sin and cos of the remainder r + y
# (|r| <= pi/4, y its tail) come from the minimax polynomials of fdlibm's __kernel_sin and
# __kernel_cos (degree 13 and 14, error below 2^-58 on [-pi/4, pi/4]).
TWO_OVER_PI = 6.36619772367581382433e-01
PIO2_1 = 1.57079632673412561417e+00   # the first 33 bits of pi/2
PIO2_2 = 6.07710050630396597660e-11   # the next 33
PIO2_2T = 2.02226624879595063154e-21  # pi/2 - PIO2_1 - PIO2_2
SIN_C = (-1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04,
         2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10)
COS_C = (4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05,
         -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11)
#: beyond this |x| (k >= 2^19) the angles go to libm (a pole-slipping machine reaches it only
#: after ~10^5 turns; ``x_max`` is 1e6)
SINCOS_MAX = 2.0 ** 19 * (np.pi / 2)
S1, S2, S3, S4, S5, S6 = SIN_C
C1, C2, C3, C4, C5, C6 = COS_C


@njit(cache=True, inline="always", fastmath=False)
def sincos(x):  # pragma: no cover - compiled
    """``(sin x, cos x)`` for ``|x| <= SINCOS_MAX`` (see above; NaN for a non-finite ``x``)."""
    k = np.floor(x * TWO_OVER_PI + 0.5)
    hi = x - k * PIO2_1  # exact
    w = k * PIO2_2
    r1 = hi - w
    tail = k * PIO2_2T - ((hi - r1) - w)
    r = r1 - tail
    y = (r1 - r) - tail  # r + y = x - k pi/2 to far below an ulp of r
    z = r * r
    zz = z * z
    v = z * r
    ps = S2 + z * (S3 + z * S4) + z * zz * (S5 + z * S6)
    sn = r - ((z * (0.5 * y - v * ps) - y) - v * S1)
    pc = z * (C1 + z * (C2 + z * C3)) + zz * zz * (C4 + z * (C5 + z * C6))
    hz = 0.5 * z
    w1 = 1.0 - hz
    cn = w1 + (((1.0 - w1) - hz) + (z * pc - r * y))
    q = np.int64(k)  # the quadrant: x = k pi/2 + r
    swap = (q & 1) == 1
    so = cn if swap else sn
    co = sn if swap else cn
    return so * (1.0 - float(q & 2)), co * (1.0 - float((q + 1) & 2))



def _with_sincos(fn_name: str):
    """``swing_numba.<fn_name>`` (``swing_resync`` or ``swing_no_slip``) on a copy of
    ``swing_rhs_one`` whose angle loop calls :func:`sincos` (angles beyond SINCOS_MAX would
    need libm; this benchmark's states stay far below it)."""
    src = inspect.getsource(swing_numba.swing_rhs_one.py_func).replace(
        "@njit(cache=True, fastmath=False)\n", "")
    old = ("        d = y[2 * i + 1]\n        cs[i] = np.cos(d)\n        cs[m + i] = np.sin(d)")
    assert old in src, "swing_rhs_one's angle loop changed: update this benchmark"
    src = src.replace(old, "        sn, cn = sincos(y[2 * i + 1])\n        cs[i] = cn\n        cs[m + i] = sn")
    g = dict(vars(swing_numba), sincos=sincos)
    exec(compile(src, "<swing_rhs_one with sincos>", "exec"), g)
    one = njit(fastmath=False)(g["swing_rhs_one"])
    outer = inspect.getsource(getattr(swing_numba, fn_name).py_func).replace(
        "@njit(cache=True, fastmath=False)\n", "")
    g2 = dict(vars(swing_numba), swing_rhs_one=one)
    exec(compile(outer, f"<{fn_name} with sincos>", "exec"), g2)
    return njit(fastmath=False)(g2[fn_name])


def check(n: int) -> None:
    import mpmath

    rng = np.random.default_rng(1)
    xs = np.concatenate([rng.uniform(-4, 4, n), rng.uniform(-SINCOS_MAX, SINCOS_MAX, n // 3),
                         np.arange(-40, 40) * (np.pi / 2)])
    worst = {"ours": [0.0, 0.0], "libm": [0.0, 0.0]}
    with mpmath.workprec(200):
        for x in xs:
            exact = (mpmath.sin(x), mpmath.cos(x))
            for name, vals in (("ours", sincos(float(x))), ("libm", (np.sin(x), np.cos(x)))):
                for j in range(2):
                    ulp = np.spacing(abs(float(exact[j])))
                    worst[name][j] = max(worst[name][j], float(abs(mpmath.mpf(vals[j]) - exact[j]) / ulp))
    print(f"{xs.size} angles, max error in ulps of the exact value (sin, cos): "
          f"sincos {worst['ours'][0]:.2f}, {worst['ours'][1]:.2f}; libm {worst['libm'][0]:.2f}, "
          f"{worst['libm'][1]:.2f}")


def run(grid: str, n: int) -> None:
    s = zx.load_system(grid)
    x = sample_box(s.region, n, seed=0)
    p = ZubovParams(M=250.0, alpha=0.08, delta_I=1e-6, t_max=2000.0)
    libm = s.numba_rhs()
    ours = dataclasses.replace(libm, fn=_with_sincos(libm.fn.py_func.__name__))
    best, res = {}, {}
    for h in (libm, ours):
        kernel.integrate_kernel(s, x[:8], p, hook=h)  # compile
    for _ in range(2):
        for name, h in (("libm", libm), ("sincos", ours)):
            c0 = time.process_time()
            r = kernel.integrate_kernel(s, x, p, hook=h)
            us = 1e6 * (time.process_time() - c0) / r.n_steps.sum()
            best[name] = min(best.get(name, np.inf), us)
            res[name] = r
    a, b = res["libm"], res["sincos"]
    both = (a.V < 0.99) & (b.V < 0.99)
    print(f"{grid} {s.stability} N={n}: libm {best['libm']:.3f} us per sample-step, sincos "
          f"{best['sincos']:.3f} ({best['libm'] / best['sincos']:.2f}x); steps per sample "
          f"{a.n_steps.mean():.1f} / {b.n_steps.mean():.1f}; max |dV| (V < 0.99) "
          f"{np.abs(a.V - b.V)[both].max():.1e}; verdicts that differ "
          f"{int((a.converged != b.converged).sum())}", flush=True)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="NE39 states")
    ap.add_argument("--wecc", type=int, default=120, help="WECC states (0: none)")
    ap.add_argument("--check", type=int, default=3000, help="angles for the mpmath check (0: none)")
    args = ap.parse_args(argv)
    if args.check:
        check(args.check)
    run("ne39", args.n)
    if args.wecc:
        run("wecc", args.wecc)


if __name__ == "__main__":
    main()
