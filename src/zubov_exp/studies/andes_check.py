"""CCTs of bolted faults on ``wecc`` against ANDES's own time-domain simulation of the case.

The check of the grid code against a tool that no one here wrote. For each fault (a bolted
three-phase fault at a bus, cleared without tripping a branch):

- **ours**: :func:`zubov_exp.critical_clearing_time` with ``method="time_domain"`` on the
  system ``conf/system/wecc.yaml`` (Kron-reduced classical model, scipy DOP853, the no-slip
  verdict of :mod:`zubov_exp.transient.criterion`);
- **ANDES**: the case file itself (``wecc/wecc_gencls.xlsx``) in ANDES 2.0.0's
  time-domain simulation (its GENCLS machines on the full network, implicit trapezoidal
  rule), with these settings (``/work/shared/FACTS.md``, "Grids from case files"):

  * loads constant impedance (``PQ``: ``p2z = q2z = 1``, the other shares 0);
  * the fault an ANDES ``Fault`` with ``xf = 1e-6``, ``rf = 0`` (its default 1e-4 raises
    CCTs by 0.4-11 ms against a deleted bus), ``TDS.config.max_iter = 50`` (the default 15
    fails at fault-on), applied at ``t_fault = 0.5`` s (an event at t = 0 is skipped) and
    all times shifted by it; the case's own ``Fault`` rows are switched off;
  * after clearing, Newton starts from the linear network's solution for the machines'
    EMFs at that instant (:func:`_linear_restart`; ANDES's own restart, the pre-fault
    algebraic values, can converge to a false root with zero voltage at the faulted bus),
    and every run's faulted-bus voltage at the first step after clearing is recorded
    (``min_v_after``: the lowest over a search; a false root would show it near 0);
  * the no-slip criterion on its angles: unstable if a machine's angle from the
    inertia-weighted centre of angle drifts more than 2 pi from its pre-fault value within
    ``t_after`` s after clearing, stable otherwise.

  ANDES's CCT is found by bisection to ``tol`` from a bracket around ours whose two ends
  ANDES itself confirms (widened until it does), so it does not rest on our number; its
  ``seconds`` are those of that search, and ``seconds_bisection`` the cost of a plain
  bisection over ``t_range`` at ``tol`` at the same seconds per run (what a power engineer
  would spend without a guess).

``python -m zubov_exp.studies.andes_check [--buses ...] [--tol ...]`` writes
``paper_figures/metrics/wecc/andes_cct.json`` (both CCTs per fault, the difference, the
seconds per CCT of each). One ANDES run of the 179-bus case takes several seconds, a CCT
about a minute.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

#: Faulted buses of the shipped check (non-generator buses of wecc spread over the system).
#: For five of them (140, 130, 90, 14, 50) ANDES's Newton fails at some clearing time (time
#: step reduced to zero, at fault-on or at clearing; xf = 1e-5 or max_iter = 100 does not
#: help): their rows record that; the other six are compared.
DEFAULT_BUSES = (2, 31, 75, 160, 40, 140, 170, 130, 90, 14, 50)
CASE = "wecc/wecc_gencls.xlsx"
T_FAULT, T_AFTER, XF, MAX_ITER = 0.5, 10.0, 1e-6, 50


def _load_andes(case: str, bus: int, t_fault: float, t_clear: float, *, xf: float = XF):
    """An ANDES system of ``case`` with one bolted fault at ``bus`` on ``[t_fault, t_fault +
    t_clear]``, constant-impedance loads and the case's own faults off; set up, flow solved."""
    import andes

    from zubov_exp.systems.grid import andes_case_path

    andes.config_logger(40)
    ss = andes.load(str(andes_case_path(case)), setup=False, no_output=True,
                    default_config=True)
    old = list(ss.Fault.idx.v) if ss.Fault.n else []
    ss.add("Fault", {"bus": bus, "tf": t_fault, "tc": t_fault + t_clear, "xf": xf, "rf": 0.0,
                     "idx": "zubov_check"})
    for key, value in (("p2p", 0.0), ("p2i", 0.0), ("p2z", 1.0), ("q2q", 0.0), ("q2i", 0.0),
                       ("q2z", 1.0)):
        setattr(ss.PQ.config, key, value)
    ss.setup()
    for idx in old:
        ss.Fault.set_status(idx, 0)
    if not ss.PFlow.run():
        raise RuntimeError(f"ANDES: the power flow of {case} did not converge")
    return ss


def _linear_restart(ss, grid):
    """Patch ``ss.Fault.clear_fault``: after ANDES's own restore, set the bus voltages to the
    solution of the linear network (constant-impedance loads, each machine's EMF behind
    x'_d) for the machines' angles at clearing, so that Newton starts next to the true root."""
    net = grid.network
    n = len(net.bus_ids)
    Y = np.array(net.Y_loaded)
    rows = net.gen_rows
    y = 1.0 / (1j * net.xd)
    Y[rows, rows] += y
    # ANDES's GENCLS rows -> our machines (ordered by their static generator's idx)
    from zubov_exp.systems.grid import andes_case

    _, table = andes_case(grid.network_spec.split(":", 1)[1])
    ours = {idx: k for k, idx in enumerate(table["idx"])}
    order = np.array([ours[i] for i in ss.GENCLS.idx.v])
    bus_pos = np.array([net.bus_rows[int(b)] for b in ss.Bus.idx.v])
    original = ss.Fault.clear_fault

    def clear_fault(is_time):
        action = original(is_time)
        if action:
            delta = np.empty(len(order))
            delta[order] = ss.dae.x[ss.GENCLS.delta.a]
            rhs = np.zeros(n, dtype=complex)
            np.add.at(rhs, rows, y * grid.E * np.exp(1j * delta))
            V = np.linalg.solve(Y, rhs)[bus_pos]
            ss.dae.y[ss.Bus.a.a] = np.angle(V)
            ss.dae.y[ss.Bus.v.a] = np.abs(V)
        return action

    ss.Fault.clear_fault = clear_fault


def andes_run(grid, bus: int, t_clear: float, *, t_fault: float = T_FAULT,
              t_after: float = T_AFTER, xf: float = XF) -> dict:
    """One ANDES time-domain run of a fault at ``bus`` cleared after ``t_clear`` s: its
    no-slip verdict, the largest COI-relative angle drift, the lowest bus voltage after
    clearing and the seconds it took."""
    start = time.perf_counter()
    ss = _load_andes(CASE if grid.network_spec == f"andes:{CASE}" else
                     grid.network_spec.split(":", 1)[1], bus, t_fault, t_clear, xf=xf)
    _linear_restart(ss, grid)
    ss.TDS.config.tf = t_fault + t_clear + t_after
    ss.TDS.config.max_iter = MAX_ITER
    ss.TDS.config.no_tqdm = 1
    ss.TDS.config.criteria = 0  # its own angle-separation stop; the no-slip test is ours
    ss.TDS.run()
    if ss.TDS.busted or ss.exit_code != 0:
        raise RuntimeError(f"ANDES TDS failed for a fault at bus {bus}, t_clear {t_clear:g} s")
    ts = ss.dae.ts
    t = np.asarray(ts.t)
    delta = np.asarray(ts.x)[:, ss.GENCLS.delta.a]
    M = np.asarray(ss.GENCLS.M.v, dtype=np.float64)
    coi = delta - ((delta * M).sum(1) / M.sum())[:, None]
    drift = np.abs(coi - coi[0]).max(1)
    after = np.flatnonzero(t > t_fault + t_clear + 1e-9)
    # the faulted bus's voltage at the first step after clearing: a false root sits at ~0
    v_after = np.asarray(ts.y)[after[0], ss.Bus.v.a][list(ss.Bus.idx.v).index(bus)]
    return {"t_clear": float(t_clear), "stable": bool(drift.max() <= 2.0 * np.pi),
            "max_drift": float(drift.max()), "min_v_after": float(v_after),
            "seconds": time.perf_counter() - start}


def andes_cct(grid, bus: int, guess: float, *, tol: float = 1e-3, width: float = 0.02,
              t_range=(0.01, 1.0), **run_kw) -> dict:
    """ANDES's CCT of a fault at ``bus`` by bisection to ``tol`` from a bracket around
    ``guess`` whose ends ANDES confirms (stable below, unstable above; widened by
    ``width`` steps until they are)."""
    start = time.perf_counter()
    runs: list[dict] = []

    def stable(tc):
        r = andes_run(grid, bus, tc, **run_kw)
        runs.append(r)
        return r["stable"]

    lo, hi = max(t_range[0], guess - width), min(t_range[1], guess + width)
    while not stable(lo):
        if lo <= t_range[0]:
            return _andes_result(float("nan"), (t_range[0], t_range[0]), runs, start, tol,
                                 t_range, "unstable_at_start")
        hi, lo = lo, max(t_range[0], lo - width)
    while stable(hi):
        if hi >= t_range[1]:
            return _andes_result(float("nan"), (t_range[1], t_range[1]), runs, start, tol,
                                 t_range, "stable_at_end")
        lo, hi = hi, min(t_range[1], hi + width)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if stable(mid):
            lo = mid
        else:
            hi = mid
    return _andes_result(0.5 * (lo + hi), (lo, hi), runs, start, tol, t_range, "ok")


def _andes_result(cct, bracket, runs, start, tol, t_range, status) -> dict:
    per_run = float(np.mean([r["seconds"] for r in runs]))
    blind = 2 + math.ceil(math.log2((t_range[1] - t_range[0]) / tol))
    return {"cct": cct, "bracket": list(bracket), "status": status, "n_runs": len(runs),
            "seconds": time.perf_counter() - start, "seconds_per_run": per_run,
            "seconds_bisection": blind * per_run, "runs_bisection": blind,
            "min_v_after": min(r["min_v_after"] for r in runs), "runs": runs}


def check(buses=DEFAULT_BUSES, *, tol: float = 1e-3, t_range=(0.01, 1.0), system=None,
          echo=print) -> dict:
    """Both CCTs of each fault of ``buses`` (see the module docstring); the JSON's content."""
    import zubov_exp as zx

    grid = system if system is not None else zx.load_system("wecc")
    faults = []
    for bus in buses:
        t0 = time.perf_counter()
        ours = zx.critical_clearing_time(grid, int(bus), method="time_domain", tol=tol,
                                         t_range=tuple(t_range))
        ours_s = time.perf_counter() - t0
        row = {"bus": int(bus), "cct": ours.cct, "bracket": list(ours.bracket),
               "status": ours.status, "seconds": ours_s}
        if ours.status == "ok":
            try:
                row["andes"] = andes_cct(grid, int(bus), ours.cct, tol=tol, t_range=t_range)
                row["diff_ms"] = 1e3 * (row["andes"]["cct"] - ours.cct)
            except RuntimeError as err:  # ANDES's own Newton gave up: recorded, not hidden
                row["andes"] = {"status": "andes_failed", "error": str(err)}
        faults.append(row)
        echo(f"bus {bus}: ours {ours.cct:.4f} s ({ours_s:.2f} s), ANDES "
             f"{row.get('andes', {}).get('cct', float('nan')):.4f} s "
             f"({row.get('andes', {}).get('seconds', float('nan')):.0f} s), diff "
             f"{row.get('diff_ms', float('nan')):+.2f} ms")
    done = [f for f in faults if "diff_ms" in f and np.isfinite(f["diff_ms"])]
    summary = {
        "n_faults": len(faults), "n_compared": len(done),
        "n_andes_failed": sum(f.get("andes", {}).get("status") == "andes_failed" for f in faults),
        "max_abs_diff_ms": max((abs(f["diff_ms"]) for f in done), default=None),
        "n_within_5ms": sum(abs(f["diff_ms"]) <= 5.0 for f in done),
        "seconds_per_cct_ours": float(np.mean([f["seconds"] for f in faults])),
        "seconds_per_cct_andes": (float(np.mean([f["andes"]["seconds"] for f in done]))
                                  if done else None),
        "seconds_per_cct_andes_bisection": (float(np.mean(
            [f["andes"]["seconds_bisection"] for f in done])) if done else None),
        "andes_seconds_per_run": (float(np.mean([f["andes"]["seconds_per_run"] for f in done]))
                                  if done else None),
        "min_v_after_clearing": min((f["andes"]["min_v_after"] for f in done), default=None),
    }
    return {"system": grid.name, "case": grid.network_spec,
            "settings": {"tol": tol, "t_range": list(t_range), "t_fault": T_FAULT,
                         "t_after": T_AFTER, "xf": XF, "max_iter": MAX_ITER,
                         "loads": "constant impedance (p2z = q2z = 1)",
                         "criterion": "no slip: COI-relative angle drift <= 2 pi",
                         "restart": "linear network solution after clearing"},
            "faults": faults, "summary": summary}


def main(argv=None) -> int:
    from zubov_exp.paths import REPO_ROOT
    from zubov_exp.profile import refuse_without_small_form

    refuse_without_small_form()

    ap = argparse.ArgumentParser(prog="python -m zubov_exp.studies.andes_check",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--buses", type=int, nargs="+", default=list(DEFAULT_BUSES))
    ap.add_argument("--tol", type=float, default=1e-3)
    ap.add_argument("--out", default=str(REPO_ROOT / "paper_figures" / "metrics" / "wecc" /
                                         "andes_cct.json"))
    args = ap.parse_args(argv)
    table = check(args.buses, tol=args.tol)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(table, indent=2) + "\n")
    print(json.dumps(table["summary"], indent=2))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
