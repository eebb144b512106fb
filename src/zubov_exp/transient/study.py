"""A grid's CCT study: its fault cases, three methods, one JSON table and two figures.

In the pipeline: ``python -m zubov_exp +experiment=ne39_cct`` (app stage ``cct``, the
``ne39_cct`` stage of ``dvc.yaml``; ``+experiment=wecc_cct`` the same on WECC); by hand
also ``python -m zubov_exp.transient.study --out FILE.json [--figures DIR] [--model DIR]
[--cases N]`` on NE39, whose defaults are the ``ne39_cct`` stage's
(:class:`zubov_exp.config.CCTConfig`: its cases, model ``models/ne39_transient``, ``tol``,
``t_range``; the system ``conf/system/ne39.yaml``), so that it computes the stage's table.

Cases: ``CCTConfig.fault_cases``, each a faulted bus and the branch opened at clearing (or
none); NE39's default: a fault at each generator bus 30-39 cleared without a trip, and six
faults cleared by opening a branch at the bus. Each case gets a CCT by ``time_domain`` (the reference),
``zubov`` and, without a trip, ``nn`` (the model's own system only); the table holds each
CCT, its bracket and cost, ``|zubov - time_domain|`` and ``|nn - time_domain|`` in ms, and
the seconds per CCT of each method (``nn`` with and without its fault-on trajectory), and
the ``nn`` batch: the no-trip cases in one call, timed :data:`NN_BATCH_REPEATS` times, also
with the weights cast to float32 (one untimed ``nn`` call first). The
JSON is rewritten after every case and a rerun with the same settings skips the cases it
already holds. A method that finds no CCT (NaN) says why, in the log line and as ``why`` in
the table (:func:`nan_reason`). With ``andes`` (the JSON that
:mod:`zubov_exp.studies.andes_check` wrote for the same grid) the table also holds ANDES's
CCTs and seconds per CCT of the no-trip cases it has, and the summary the speed-up of each
method over ANDES (:func:`andes_reference`). Figures: ``<prefix>_V.png`` (V of Algorithm 1
and V_NN of ``x_f(t_c)`` against ``t_c`` for four cases, CCTs marked) and
``<prefix>_bars.png`` (CCT by case and method); the prefix is the experiment's name
(``ne39_cct``, ``wecc_cct``).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from zubov_exp.transient.cct import (
    DEFAULT_ALPHA,
    DEFAULT_M,
    METHODS,
    OK,
    STABLE_AT_END,
    UNDECIDED_RUN,
    UNSTABLE_AT_START,
)

LINES = {"time_domain": {"color": "k", "ls": "-"}, "zubov": {"color": "C0", "ls": ":"},
         "nn": {"color": "C1", "ls": "-."}}


def case_label(bus: int, line) -> str:
    return f"{bus}" if line is None else f"{bus} / {line[0]}-{line[1]}"


def default_cases() -> tuple[list[tuple], list[tuple]]:
    """The NE39 study's cases and figure cases (:class:`zubov_exp.config.CCTConfig`'s
    defaults) as ``[(bus, None or (a, b))]``."""
    from zubov_exp.config import CCTConfig, fault_case_list

    c = CCTConfig()
    return (fault_case_list("cct.fault_cases", c.fault_cases),
            fault_case_list("cct.figure_cases", c.figure_cases))


#: ``time_domain``: what :attr:`~zubov_exp.transient.criterion.Verdict.reason` means.
_VERDICT_REASONS = {"pole_slip": "a pole slip", "resynchronised": "a group pole slip",
                    "returned": "a return to equilibrium",
                    "t_max": "neither a return to equilibrium nor a pole slip by t_max"}


def nan_reason(res) -> str | None:
    """Why a :class:`~zubov_exp.transient.cct.CCTResult` holds no CCT (NaN), from its
    ``status`` and what its search recorded in ``details``; None when it holds one.

    ``stable_at_end``: no switch in ``t_range``; ``unstable_at_start``: unstable already at
    its first clearing time (and what said so); ``undecided``: a time-domain run that
    neither settled nor slipped. For ``nn`` also how many of the states at clearing it judged
    lay outside the model's region, which counts them unstable (``predict_doa``): a CCT
    found so errs early."""
    if res.status == OK:
        return None
    lo, hi = res.bracket
    d = res.details
    if res.status == STABLE_AT_END:
        why = f"no switch in t_range: stable at every clearing time tried, up to {hi:g} s"
    elif res.status == UNSTABLE_AT_START:
        why = f"already unstable at the first clearing time tried, {lo:g} s"
        if d.get("runs"):
            run = d["runs"][0]
            why += (f": {_VERDICT_REASONS.get(run['reason'], run['reason'])} "
                    f"{run['t']:.3g} s after clearing")
        elif d.get("levels") and d["levels"][0].get("status"):
            why += f": Algorithm 1 stopped with {d['levels'][0]['status'][0]}"
        elif res.method == "nn" and "level" in d:
            why += f": V_NN >= {d['level']:g} there"
    elif res.status == UNDECIDED_RUN:
        t = d.get("undecided_t")
        why = ("a time-domain run stayed undecided"
               + ("" if t is None else f" (cleared at {t:g} s)") + ": "
               + _VERDICT_REASONS["t_max"])
    else:  # pragma: no cover - every status of cct.py is named above
        why = f"status {res.status!r}"
    if res.method == "nn" and d.get("levels"):
        out = d.get("n_outside_region", sum(lv.get("outside_model_region", 0) for lv in d["levels"]))
        judged = sum(lv.get("judged", len(lv["t_clear"])) for lv in d["levels"])
        if out:
            why += (f"; {'all' if out == judged else f'{out} of the'} {judged} states at "
                    "clearing judged lay outside the model's region, which counts them unstable")
    return why


def _log_entry(method: str, r: dict) -> str:
    """One method's part of a case's log line: the CCT, or NaN and why."""
    if r["status"] == OK:
        return f"{method} {r['cct']:.4f} s ({r['wall_time']:.3g} s)"
    return f"{method} nan s ({r.get('why') or r['status']}; {r['wall_time']:.3g} s)"


def _row(res) -> dict:
    """The table's entry for one CCTResult (the per-run details stay out, but their size),
    with ``why`` where it holds no CCT."""
    keep = {k: v for k, v in res.to_dict().items() if k != "details"}
    if res.status != OK:
        keep["why"] = nan_reason(res)
    d = res.details
    keep["seconds_fault_on"] = d.get("seconds_fault_on")
    if "levels" in d:
        keep["contradictions"] = sum(len(lv.get("contradictions", [])) for lv in d["levels"])
        if res.method == "nn":
            keep["outside_model_region"] = sum(lv.get("outside_model_region", 0) for lv in d["levels"])
    if "runs" in d:
        keep["reasons"] = sorted({r["reason"] for r in d["runs"]})
    return keep


def run_case(system, bus, line, model, settings: dict) -> dict:
    from zubov_exp.transient import critical_clearing_time

    kw = {"tol": settings["tol"], "t_range": tuple(settings["t_range"])}
    row = {"case": case_label(bus, line), "bus": bus, "tripped_line": None if line is None else list(line)}
    for method in METHODS:
        if method == "nn" and (model is None or line is not None):
            row[method] = None
            continue
        res = critical_clearing_time(system, bus, line, method=method,
                                     model=model if method == "nn" else None, **kw)
        row[method] = _row(res)
    td = row["time_domain"]["cct"]
    for method in ("zubov", "nn"):
        r = row[method]
        row[f"{method}_error_ms"] = (abs(r["cct"] - td) * 1e3
                                     if r is not None and r["status"] == "ok" and np.isfinite(td) else None)
    return row


#: ``nn`` batch: calls timed (their median is the headline; a call takes milliseconds, so one
#: sample on a shared machine is mostly noise).
NN_BATCH_REPEATS = 7


def warm_up_nn(system, model, settings: dict, bus: int) -> float:
    """One untimed ``nn`` CCT (a fault at ``bus``, no trip), so that no table row carries the
    first call's one-off costs (loading, or on a fresh checkout compiling, the numba fault-on
    kernels; torch's first calls). Returns its seconds."""
    from zubov_exp.transient import critical_clearing_time

    start = time.perf_counter()
    critical_clearing_time(system, bus, None, method="nn", model=model, tol=settings["tol"],
                           t_range=tuple(settings["t_range"]))
    return time.perf_counter() - start


def warm_up_zubov(system, bus: int, line, settings: dict) -> float:
    """Algorithm 1 on two states at clearing of one case, untimed, so that the first row's
    ``zubov`` seconds do not carry the one-off cost of loading (or, after a change of the
    solver code, compiling) its kernel for this grid. Returns its seconds."""
    from zubov_exp.solvers import zubov_values
    from zubov_exp.transient.faults import FaultCase, fault_case

    start = time.perf_counter()
    case = fault_case(system, bus, line)
    post = case.post("no_slip")
    t = np.asarray(settings["t_range"], dtype=np.float64)
    zubov_values(post, FaultCase.cleared(post, case.fault_on(t[1])(t), t),
                 M=DEFAULT_M, alpha=DEFAULT_ALPHA)
    return time.perf_counter() - start


def nn_batch(system, cases, model, settings: dict, rows: list[dict],
             repeats: int = NN_BATCH_REPEATS) -> dict:
    """The ``nn`` CCTs of ``cases`` in one :func:`critical_clearing_times` call (a contingency
    list screened at once), ``repeats`` times; checked against the one-case-at-a-time rows:
    the same brackets. ``seconds_per_cct``: the median call over the cases (``_best``: the
    fastest call)."""
    from zubov_exp.transient import critical_clearing_times

    kw = {"tol": settings["tol"], "t_range": tuple(settings["t_range"])}
    walls = []
    for _ in range(max(1, int(repeats))):
        start = time.perf_counter()
        res = critical_clearing_times(system, cases, method="nn", model=model, **kw)
        walls.append(time.perf_counter() - start)
    wall = float(np.median(walls))
    single = {r["case"]: r["nn"] for r in rows if r.get("nn") is not None}
    same = [single[case_label(b, l)]["bracket"] == list(r.bracket)
            for (b, l), r in zip(cases, res) if case_label(b, l) in single]
    return {"n_cases": len(cases), "wall_time": wall, "seconds_per_cct": wall / len(cases),
            "repeats": len(walls), "wall_times": walls,
            "seconds_per_cct_best": min(walls) / len(cases),
            "seconds_fault_on_per_cct": res[0].details["seconds_fault_on"],
            "predict_calls": res[0].details["predict_calls"], "marches": res[0].details["marches"],
            "same_brackets_as_single": bool(all(same)) if same else None,
            "cct": [r.cct for r in res],
            "why": {case_label(b, l): nan_reason(r) for (b, l), r in zip(cases, res)
                    if r.status != OK}}


def andes_reference(path, system_name: str) -> dict:
    """ANDES's CCTs of a grid from the JSON :mod:`zubov_exp.studies.andes_check` wrote:
    ``faults`` maps the case label of each fault ANDES found a CCT for (no trip) to its
    ``cct``, ``seconds`` (ANDES's search, measured: bisection from a bracket around ours that
    ANDES confirmed) and ``seconds_bisection`` (a plain bisection over its ``t_range`` at
    its ``tol``, at the same seconds per run); ``failed``: the buses where ANDES failed.
    A file of another grid than ``system_name`` is refused (one line)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
        faults = list(data["faults"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"cct.andes must be the JSON of ANDES CCTs that studies/andes_check "
                         f"wrote, got {str(path)!r} ({type(exc).__name__}: {exc})") from None
    if data.get("system") != system_name:
        raise ValueError(f"cct.andes: {str(path)!r} holds ANDES CCTs of system "
                         f"{data.get('system')!r}, not of {system_name!r}")
    ok, failed = {}, []
    for f in faults:
        a = f.get("andes") or {}
        if a.get("status") == OK:
            ok[case_label(int(f["bus"]), None)] = {
                k: a.get(k) for k in ("cct", "bracket", "seconds", "seconds_bisection",
                                      "n_runs", "seconds_per_run")}
        else:
            failed.append(int(f["bus"]))
    from zubov_exp.paths import REPO_ROOT

    source = path.resolve()
    source = source.relative_to(REPO_ROOT) if source.is_relative_to(REPO_ROOT) else source
    return {"source": str(source), "settings": data.get("settings"), "faults": ok,
            "failed": failed}


def _andes_summary(rows: list[dict], andes: dict, batch: dict | None) -> dict:
    """ANDES's seconds per CCT over the study's cases it has, each method's on the same
    cases, the ratios (``ratio_andes_to_<method>``: ANDES's measured search;
    ``ratio_andes_bisection_to_<method>``: its plain bisection) and how far ANDES's CCTs lie
    from ``time_domain``'s. The ``nn`` batch covers all no-trip cases of the study, which
    may be more than ANDES's: its ratios set seconds per CCT against seconds per CCT."""
    ref = andes["faults"]
    both = [r for r in rows if r["case"] in ref]
    out = {"andes_cases": len(both)}
    if not both:
        return out
    guided = float(np.mean([ref[r["case"]]["seconds"] for r in both]))
    bisection = float(np.mean([ref[r["case"]]["seconds_bisection"] for r in both]))
    out.update(seconds_per_cct_andes=guided, seconds_per_cct_andes_bisection=bisection)
    per = {m: [r[m]["wall_time"] for r in both if r[m] is not None] for m in METHODS}
    if batch is not None:
        per["nn_batch"] = [batch["seconds_per_cct"]]
    for m, walls in per.items():
        own = float(np.mean(walls)) if walls and (m == "nn_batch" or len(walls) == len(both)) else None
        out[f"seconds_per_cct_{m}_on_andes_cases"] = own
        out[f"ratio_andes_to_{m}"] = guided / own if own else None
        out[f"ratio_andes_bisection_to_{m}"] = bisection / own if own else None
    diffs = [abs(ref[r["case"]]["cct"] - r["time_domain"]["cct"]) * 1e3 for r in both
             if r["time_domain"]["status"] == OK]
    out["andes_max_diff_ms_to_time_domain"] = max(diffs) if diffs else None
    return out


def summarize(rows: list[dict], batch: dict | None = None,
              batch32: dict | None = None, andes: dict | None = None) -> dict:
    """The study's headline numbers from its rows, its ``nn`` batch, (optionally) the
    same batch with the model's weights cast to float32 (``*_float32``; its brackets are
    checked against the float64 rows) and (optionally) ANDES's CCTs of the same grid
    (:func:`andes_reference`; :func:`_andes_summary`'s keys)."""
    out = {}
    for method in METHODS:
        walls = [r[method]["wall_time"] for r in rows if r[method] is not None]
        out[f"seconds_per_cct_{method}"] = float(np.mean(walls)) if walls else None
    nn = [r["nn"] for r in rows if r["nn"] is not None]
    if nn:
        out["seconds_per_cct_nn_without_fault_on"] = float(np.mean(
            [r["wall_time"] - r["seconds_fault_on"] for r in nn]))
    td, zb, nnt = (out[f"seconds_per_cct_{m}"] for m in METHODS)
    out["ratio_zubov_to_time_domain"] = zb / td if td and zb else None
    # the same cases on both sides of the nn ratio: those nn ran on
    td_nn = [r["time_domain"]["wall_time"] for r in rows if r["nn"] is not None]
    out["ratio_time_domain_to_nn"] = float(np.mean(td_nn)) / nnt if nnt else None
    if nn:
        out["ratio_time_domain_to_nn_without_fault_on"] = (
            float(np.mean(td_nn)) / out["seconds_per_cct_nn_without_fault_on"])
    if batch is not None:  # the same cases on both sides again: those of the batch
        out["seconds_per_cct_nn_batch"] = batch["seconds_per_cct"]
        out["seconds_per_cct_nn_batch_best"] = batch.get("seconds_per_cct_best")
        out["nn_batch_cases"] = batch["n_cases"]
        same = bool(td_nn) and batch["n_cases"] == len(td_nn)
        out["ratio_time_domain_to_nn_batch"] = (float(np.mean(td_nn)) / batch["seconds_per_cct"]
                                                if same else None)
        best = batch.get("seconds_per_cct_best")
        out["ratio_time_domain_to_nn_batch_best"] = (float(np.mean(td_nn)) / best
                                                     if same and best else None)
    if batch32 is not None:
        same = bool(td_nn) and batch32["n_cases"] == len(td_nn)
        out["seconds_per_cct_nn_batch_float32"] = batch32["seconds_per_cct"]
        out["ratio_time_domain_to_nn_batch_float32"] = (
            float(np.mean(td_nn)) / batch32["seconds_per_cct"] if same else None)
        out["nn_batch_float32_same_brackets"] = batch32.get("same_brackets_as_single")
    for method, limit in (("zubov", 3.0), ("nn", 20.0)):
        errs = [r[f"{method}_error_ms"] for r in rows if r[method] is not None]
        ok = [e for e in errs if e is not None]
        out[f"{method}_cases"] = len(errs)
        out[f"{method}_within_{limit:g}ms"] = sum(e <= limit for e in ok)
        out[f"{method}_max_error_ms"] = max(ok) if ok else None
        out[f"{method}_status_differs"] = sum(
            r[method]["status"] != r["time_domain"]["status"] for r in rows if r[method] is not None)
    if andes is not None:
        out.update(_andes_summary(rows, andes, batch))
    return out


def v_curves(system, bus, line, model, t_range, n: int, zkw: dict) -> dict:
    """V (Algorithm 1, no-slip) and V_NN of ``x_f(t_c)`` on ``n`` clearing times."""
    from zubov_exp.solvers import zubov_values
    from zubov_exp.transient.faults import FaultCase, fault_case

    case = fault_case(system, bus, line)
    post = case.post("no_slip")
    t = np.linspace(*t_range, n)
    x = case.fault_on(t_range[1])(t)
    out = {"t_clear": t.tolist(),
           "V": np.asarray(zubov_values(post, FaultCase.cleared(post, x, t), **zkw).V).tolist()}
    if model is not None and line is None:
        out["V_NN"] = np.asarray(model(x), dtype=float).tolist()
    return out


def plot_v_curves(curves: list[dict], path, model_label: str = "V_NN"):
    """V of x_f(t_c) against t_c for up to four cases (Algorithm 1, and ``model_label`` for
    the curves that carry V_NN)."""
    from zubov_exp.plotting.style import new_figure, save

    fig, axes = new_figure(nrows=2, ncols=2, figsize=(10, 7), sharey=True)
    for ax, c in zip(axes.ravel(), curves):
        ax.plot(c["t_clear"], c["V"], "o-", ms=3, label="V (Algorithm 1, no-slip)")
        if "V_NN" in c:
            ax.plot(c["t_clear"], c["V_NN"], "s--", ms=3, label=model_label)
        for key, style in LINES.items():
            if c.get(key) is not None and np.isfinite(c[key]):
                ax.axvline(c[key], **style, label=f"CCT {key} {c[key]:.3f} s")
        ax.set_title(f"fault at bus {c['case']}")
        ax.set_xlabel("clearing time t_c (s)")
        ax.set_ylabel("V(x_f(t_c))")
        ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    return save(fig, path)


def plot_bars(rows: list[dict], path):
    """Grouped bars; a method that found no switch in the range gets a mark saying so."""
    from zubov_exp.plotting.style import new_figure, save

    fig, ax = new_figure(figsize=(11, 4.5))
    x = np.arange(len(rows))
    for k, method in enumerate(METHODS):
        v = [np.nan if r[method] is None else r[method]["cct"] for r in rows]
        bars = ax.bar(x + (k - 1) * 0.27, v, 0.27, label=method)
        for xi, r in zip(x, rows):
            if r[method] is not None and r[method]["status"] != "ok":
                ax.text(xi + (k - 1) * 0.27, 0.02, r[method]["status"].replace("_", " "),
                        rotation=90, ha="center", va="bottom", fontsize=7,
                        color=bars.patches[0].get_facecolor())
    ax.set_xticks(x, [r["case"] for r in rows], rotation=45, ha="right")
    ax.set_xlabel("faulted bus / tripped branch")
    ax.set_ylabel("critical clearing time (s)")
    ax.legend()
    return save(fig, path)


def run_study(system, model, settings: dict, out: Path, figures: Path | None = None,
              n_cases: int | None = None, curve_points: int = 40, echo=print,
              prefix: str = "ne39_cct", cases=None, figure_cases=None,
              andes=None) -> dict:
    """The table for ``cases[:n_cases]`` (all by default) into ``out`` (JSON, rewritten after
    every case; a rerun with the same ``settings`` skips the cases it holds), and the two
    figures ``<prefix>_V.png`` and ``<prefix>_bars.png`` into ``figures``. ``settings``:
    ``tol``, ``t_range`` and what else identifies the run (``D``, the model's folder).
    ``cases``, ``figure_cases``: ``(bus, None or (a, b))`` pairs (or the config's entries,
    :func:`zubov_exp.config.fault_case_list`); default NE39's (:func:`default_cases`).
    ``andes``: the JSON of ANDES's CCTs of this grid (:func:`andes_reference`), or None.
    Returns the table (``settings``, ``cases``, ``summary``; ``andes`` with ``andes``)."""
    from zubov_exp.config import fault_case_list

    ne39_cases, ne39_figure = default_cases()
    cases = ne39_cases if cases is None else fault_case_list("cct.fault_cases", cases)
    figure_cases = (ne39_figure if figure_cases is None
                    else fault_case_list("cct.figure_cases", figure_cases))
    reference = None if andes is None else andes_reference(andes, system.name)
    out = Path(out)
    table = json.loads(out.read_text()) if out.is_file() else {}
    if table.get("settings") != settings:
        table = {"settings": settings, "cases": []}
    done = {r["case"] for r in table["cases"]}

    if reference is not None:
        table["andes"] = reference
    else:
        table.pop("andes", None)

    def save():  # after every case, so that an interrupted run resumes where it stopped
        table["summary"] = summarize(table["cases"], table.get("nn_batch"),
                                     table.get("nn_batch_float32"), reference)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(table, indent=1) + "\n")

    nn_cases = [(b, l) for b, l in cases[:n_cases] if l is None]
    batch_due = any(table.get(k, {}).get("n_cases") != len(nn_cases)
                    for k in ("nn_batch", "nn_batch_float32"))
    todo = [(b, l) for b, l in cases[:n_cases] if case_label(b, l) not in done]
    if todo:
        echo(f"zubov warm-up (untimed): {warm_up_zubov(system, *todo[0], settings):.3g} s")
    if model is not None and nn_cases and (batch_due or any(l is None for _, l in todo)):
        echo(f"nn warm-up (untimed): {warm_up_nn(system, model, settings, nn_cases[0][0]):.3g} s")
    for bus, line in todo:
        row = run_case(system, bus, line, model, settings)
        table["cases"].append(row)
        save()
        echo(f"{row['case']:>10}: " + ", ".join(
            _log_entry(m, row[m]) for m in METHODS if row[m] is not None))
    if model is not None and nn_cases and batch_due:
        for key, m in (("nn_batch", model), ("nn_batch_float32", model.astype("float32"))):
            table[key] = nn_batch(system, nn_cases, m, settings, table["cases"])
            echo(f"nn ({m.dtype}), {len(nn_cases)} cases in one batch: "
                 f"{table[key]['wall_time']:.3g} s (median of {table[key]['repeats']} calls)")
    save()
    if figures is not None:
        t_range = settings["t_range"]
        by_case = {r["case"]: r for r in table["cases"]}
        curves = []
        for bus, line in figure_cases:
            row = by_case.get(case_label(bus, line))
            if row is None:
                continue
            td = row["time_domain"]["cct"]
            hi = min(t_range[1], 2.0 * td) if np.isfinite(td) else t_range[1]
            c = v_curves(system, bus, line, model, (t_range[0], hi), curve_points,
                         {"M": DEFAULT_M, "alpha": DEFAULT_ALPHA})
            c.update(case=row["case"], **{m: None if row[m] is None else row[m]["cct"]
                                          for m in METHODS})
            curves.append(c)
        figures = Path(figures)
        plot_v_curves(curves, figures / f"{prefix}_V.png", f"V_NN ({settings.get('model')})")
        plot_bars(table["cases"], figures / f"{prefix}_bars.png")
    return table


def main(argv=None) -> dict:
    from zubov_exp.config import CCTConfig  # the stage's settings: one set of defaults

    d = CCTConfig()
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="the JSON table")
    ap.add_argument("--figures", help="folder for ne39_cct_V.png and ne39_cct_bars.png")
    ap.add_argument("--model", default=d.model,
                    help=f"V_NN folder ('' for none; default: the ne39_cct stage's, {d.model})")
    ap.add_argument("--tol", type=float, default=d.tol)
    ap.add_argument("--t-range", type=float, nargs=2, default=tuple(d.t_range))
    ap.add_argument("--D", type=float, help="damping of every machine (default: the system's)")
    ap.add_argument("--cases", type=int, default=d.cases, help="the first N cases only")
    ap.add_argument("--curve-points", type=int, default=d.curve_points)
    args = ap.parse_args(argv)

    import torch

    import zubov_exp as zx

    torch.set_num_threads(1)
    system = zx.load_system("ne39", **({} if args.D is None else {"D": args.D}))
    model = zx.load_model(args.model) if args.model else None
    table = run_study(system, model, study_settings(args.tol, args.t_range, system.D, args.model),
                      Path(args.out), Path(args.figures) if args.figures else None,
                      args.cases, args.curve_points, echo=lambda s: print(s, flush=True))
    print(json.dumps(table["summary"], indent=1))
    for method in METHODS:  # the summary counts CCTs; say where some are missing, and why
        rows = [r for r in table.get("cases", []) if r.get(method) is not None]
        nan = [r for r in rows if r[method]["status"] != OK]
        if nan:
            print(f"{method}: no CCT for {len(nan)} of {len(rows)} cases (" + "; ".join(
                f"{r['case']}: {r[method].get('why') or r[method]['status']}" for r in nan)
                + ")", flush=True)
    return table


def study_settings(tol: float, t_range, D, model: str | None) -> dict:
    """What identifies a study's table (a rerun with other settings starts it afresh).
    ``D``: one damping for all machines (a number or an array of equal values) or a list.
    ``model_sha256`` (the model's files, :func:`~zubov_exp.models.io.model_fingerprint`) and
    ``zubov_engine`` (Algorithm 1's default pair and tolerances) are part of it: a retrained
    model or another default engine gives other CCTs, so its rerun must not reuse the cases
    of the table (it did, keyed by the model's folder alone)."""
    from zubov_exp.models.io import model_fingerprint
    from zubov_exp.solvers.choices import SOLVERS

    d = np.atleast_1d(np.asarray(D, dtype=np.float64))
    auto = SOLVERS["auto"]
    return {"tol": float(tol), "t_range": [float(v) for v in t_range],
            "D": float(d[0]) if np.all(d == d[0]) else d.tolist(),
            "model": model or None, "method_defaults": "critical_clearing_time",
            "model_sha256": model_fingerprint(model)[:16] if model else None,
            "zubov_engine": f"{auto.method} rtol {auto.rtol:g} atol {auto.atol:g}"}


if __name__ == "__main__":
    main()
