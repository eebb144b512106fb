"""``paper_figures/RESULTS.md``: the results document, written from the metrics JSON.

    python -m zubov_exp.studies.results [--metrics DIR] [--out FILE]

Every number in the document is read from a stage's JSON under ``paper_figures/metrics/``
(the stage that wrote it is named beside it), so the document cannot go stale: the dvc stage
``results`` rewrites it whenever one of those files changes. The only numbers written here
are the paper's own (and its peers'), which are the references ours are compared with.
A file or key that is missing (a stage not run yet) shows as ``-`` and is listed at the end.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional

from zubov_exp.paths import REPO_ROOT


@dataclass(frozen=True)
class Row:
    """One table row: ``label``, the value at ``key`` (dots go into nested dicts; several
    keys joined by ``|`` show as ``a / b``) of ``metrics/<file>``, shown with ``fmt``, and the
    paper's (or a peer's) value beside it."""

    label: str
    file: str
    key: str
    fmt: str = ".4g"
    reference: str = ""


@dataclass(frozen=True)
class Section:
    title: str
    text: str
    rows: tuple[Row, ...] = ()
    figures: tuple[str, ...] = ()
    table: Optional[Callable[["Metrics"], list[str]]] = None  # a table of its own


class Metrics:
    """Reads ``metrics/<file>`` once and remembers what was missing."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self._cache: dict[str, Any] = {}
        self.missing: list[str] = []

    def load(self, file: str) -> Any:
        if file not in self._cache:
            path = self.folder / file
            self._cache[file] = json.loads(path.read_text()) if path.is_file() else None
        return self._cache[file]

    def get(self, file: str, key: str) -> Any:
        value = self.load(file)
        for part in key.split("."):
            if not isinstance(value, dict) or part not in value:
                self.missing.append(f"{file}: {key}")
                return None
            value = value[part]
        return value


def fmt_value(value: Any, fmt: str = ".4g") -> str:
    """A JSON value for a table cell: ``-`` for missing or non-finite, thousands separators
    for integers, ``fmt`` for floats, ``%`` formats as percentages."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int) and not fmt.endswith("%"):
        return f"{value:,}"
    if isinstance(value, (int, float)):
        return format(float(value), fmt)
    if isinstance(value, list):
        return "[" + ", ".join(fmt_value(v, fmt) for v in value) + "]"
    return str(value)


def rows_table(metrics: Metrics, rows: tuple[Row, ...]) -> list[str]:
    with_ref = any(r.reference for r in rows)
    head = "| | ours | paper / peers | source |" if with_ref else "| | value | source |"
    out = [head, "|---" * (4 if with_ref else 3) + "|"]
    for r in rows:
        value = " / ".join(fmt_value(metrics.get(r.file, k), r.fmt) for k in r.key.split("|"))
        cells = [r.label, value]
        if with_ref:
            cells.append(r.reference)
        cells.append(f"`{r.file}` `{r.key}`")
        out.append("| " + " | ".join(cells) + " |")
    return out


def _damping_table(metrics: Metrics) -> list[str]:
    data = metrics.load("ne39_damping.json")
    if not data:
        metrics.missing.append("ne39_damping.json")
        return []
    out = ["| D | samples | stable fraction | 95 % interval | suggested M |", "|---|---|---|---|---|"]
    for r in data["rows"]:
        out.append(f"| {fmt_value(r['D'], 'g')} | {fmt_value(r['n'])} | "
                   f"{fmt_value(r['stable_fraction'], '.1%')} | "
                   f"{fmt_value(r['ci95_low'], '.1%')} - {fmt_value(r['ci95_high'], '.1%')} | "
                   f"{fmt_value(r['suggested_M'], 'g')} |")
    out.append(f"\nThe paper's data-set sizes imply a stable fraction of "
               f"{fmt_value(data['paper_implied'], '.1%')} (`ne39_damping.json` `paper_implied`).")
    return out


#: each sweep: how its member is labelled, and the key its rows are sorted by
_ABLATION_LABELS: dict[str, tuple[str, Callable[[dict], str], Callable[[dict], Any]]] = {
    "alpha": ("alpha", lambda r: fmt_value(r["alpha"], "g"), lambda r: r["alpha"]),
    "M": ("M, alpha", lambda r: f"{fmt_value(r['M'], 'g')}, "
                                f"{'20 / M = ' if r['alpha_rule'] else ''}"
                                f"{fmt_value(r['alpha_value'], '.3g')}",
          lambda r: (r["alpha_rule"], r["M"])),
    "size": ("depth x width", lambda r: f"{r['depth']} x {r['width']}",
             lambda r: (r["depth"], r["width"])),
    "data": ("training trajectories", lambda r: fmt_value(r["train_n_traj"]),
             lambda r: r["train_n_traj"]),
}


def _ablation_table(metrics: Metrics) -> list[str]:
    data = metrics.load("ablations.json")
    if not data:
        metrics.missing.append("ablations.json")
        return []
    out = []
    for sweep, (head, label, order) in _ABLATION_LABELS.items():
        block = data.get(sweep)
        if not block:
            metrics.missing.append(f"ablations.json: {sweep}")
            continue
        out += [f"\n**{sweep}** ([figure]({block['figure']})):\n",
                f"| {head} | validation RMSE | max abs error | false stable | false unstable |",
                "|---|---|---|---|---|"]
        for r in sorted(block["rows"], key=order):
            out.append(f"| {label(r)} | {fmt_value(r['val_rmse'], '.3f')} | "
                       f"{fmt_value(r['val_max_abs'], '.3f')} | "
                       f"{fmt_value(r['val_verdict_false_stable_rate'], '.1%')} | "
                       f"{fmt_value(r['val_verdict_false_unstable_rate'], '.1%')} |")
        for fit_key, against in (("fit", "the number of training trajectories"),
                                 ("fit_neurons", "the number of neurons")):
            fit = block.get(fit_key)
            if fit:
                ci = fit["slope_ci95"]
                out.append(f"\nLog-log slope of the RMSE against {against}: {fit['slope']:.3f}, "
                           f"95 % CI [{ci[0]:.3f}, {ci[1]:.3f}] ({fit['n_points']} points)" + (
                               f"; the rate -1/2 is {'inside' if fit['theory_in_ci95'] else 'outside'}"
                               " the interval" if "theory_in_ci95" in fit else "") + ".")
    return out


def list_table(metrics: Metrics, file: str, columns: tuple[tuple[str, str, str], ...],
               key: str = "") -> list[str]:
    """A table of the list of dicts at ``key`` of ``metrics/<file>`` (the file itself with no
    key), one ``(heading, field, fmt)`` per column."""
    rows = metrics.load(file) if not key else metrics.get(file, key)
    if not isinstance(rows, list):
        if key == "":
            metrics.missing.append(file)
        return []
    out = [f"`{file}`:", "", "| " + " | ".join(c[0] for c in columns) + " |",
           "|---" * len(columns) + "|"]
    rest = []  # entries without the table's first field: a summary (a fit), shown below it
    for r in rows:
        if columns[0][1] not in r:
            rest.append(r)
            continue
        out.append("| " + " | ".join(fmt_value(r.get(f), fm) for _, f, fm in columns) + " |")
    for r in rest:
        out.append("\n" + ", ".join(f"{k}: {fmt_value(v)}" for k, v in r.items()))
    return out + [""]


def _studies_table(metrics: Metrics) -> list[str]:
    scaling = (("fraction of the data", "fraction", "g"), ("training points", "train_points", ""),
               ("ROC AUC", "auc", ".4f"), ("false stable at theta 0.5", "false_stable_at_0.5", ".1%"),
               ("false unstable at theta 0.5", "false_unstable_at_0.5", ".1%"),
               ("false stable at the shipped false-unstable rate", "false_stable_at_target", ".1%"))
    out = ["**Classifier against data size** (`study_classifier_scaling`, "
           "`study_classifier_scaling_ne39_noslip`):", ""]
    out += list_table(metrics, "studies/classifier_scaling.json", scaling)
    out += list_table(metrics, "studies/classifier_scaling_ne39_noslip.json", scaling)
    out += ["**Classifier threshold** (`study_threshold`, `models/ne39` on its validation set):", ""]
    out += list_table(metrics, "studies/threshold.json",
                      (("theta", "theta", ".4g"), ("RMSE", "rmse", ".4f"),
                       ("false stable", "false_stable", ".1%"),
                       ("false unstable", "false_unstable", ".1%"), ("shipped", "shipped", "")),
                      key="rows")
    out += ["**Are the V = 1 labels right?** (`study_label_check`: the validation samples with "
            "V = 1, integrated on to a longer horizon):", ""]
    out += rows_table(metrics, (
        Row("samples with V = 1 / horizon (s)", "studies/label_check.json", "n_V_equal_1|t_max"),
        Row("still moving at the horizon / settled", "studies/label_check.json",
            "status.TIME_CAP|status.CONVERGED"),
        Row("settled below I = 250", "studies/label_check.json", "settled_below_250"),
    )) + [""]
    return out


def _scaling_table(metrics: Metrics) -> list[str]:
    """The scaling study's fits (in m at each n, in n at each grid) and its points."""
    file = "scaling/scaling.json"
    data = metrics.load(file)
    if not isinstance(data, dict):
        metrics.missing.append(file)
        return []
    fits = data.get("fits", {})
    ci = lambda c: fmt_value(c, ".2f")  # noqa: E731
    out = [f"`{file}` `fits.m.by_n_neurons` (log RMSE against log m, large budget; grids "
           f"left out as V is constant on R: "
           + (", ".join(f"{g['grid']} (m = {g['m']})" for g in fits.get("m", {}).get("excluded_grids", []))
              or "none") + "):", "",
           "| neurons n | grids | slope | 95 % interval | exponential rate | AIC(exp) - AIC(power) "
           "| log-log curvature c (95 %) | verdict |", "|---" * 8 + "|"]
    for f in fits.get("m", {}).get("by_n_neurons", []):
        curv = f.get("curvature", {})
        out.append(f"| {f['n_neurons']} | {', '.join(f['grids'])} | {fmt_value(f['power_law']['slope'], '.2f')} "
                   f"| {ci(f['power_law']['ci95'])} | {fmt_value(f['exponential']['rate'], '.3f')} "
                   f"| {fmt_value(f['delta_aic'], '.2f')} | "
                   + (f"{fmt_value(curv['c'], '.2f')} {ci(curv['ci95'])}" if curv else "-")
                   + f" | {f['verdict']} |")
    out += ["", f"`{file}` `fits.n_neurons.by_grid` (log RMSE against log n; Theorem 3: -1/2):", "",
            "| grid | m | notion | training trajectories | slope | 95 % interval |",
            "|---" * 6 + "|"]
    for f in fits.get("n_neurons", {}).get("by_grid", []):
        out.append(f"| {f['grid']} | {f['m']} | {f['stability']} | {fmt_value(f['n_train'])} "
                   f"| {fmt_value(f['slope'], '.2f')} | {ci(f['ci95'])} |")
    out.append("")
    out += list_table(metrics, file, (
        ("grid", "grid", ""), ("notion", "stability", ""), ("m", "m", ""),
        ("trajectories", "n_train", ""), ("neurons", "n_neurons", ""), ("RMSE", "rmse", ".4f"),
        ("p99 abs error", "p99_abs_error", ".3f"), ("max abs error", "max_abs_error", ".3f"),
        ("false stable", "false_stable", ".1%"), ("false unstable", "false_unstable", ".1%"),
        ("stable share of R", "val_stable_fraction", ".1%"),
        ("stable with V > 0.99", "val_stable_V_above_level", ".1%"),
        ("labels per s", "labels_per_second", ".3g"), ("training s", "training_seconds", ".3g"),
        ("shipped", "shipped", "")), key="points")
    return out


#: the paper's figures (labels of its LaTeX source) and ours: file and stage
PAPER_FIGURES = (
    ("`fig_tanh`", "tanh(z), why alpha M ~ 20 suffices", "tanh.png", "vdp"),
    ("`fig_Idistribution`", "vdP I-values with the gap", "vdp_ivalues.png", "vdp"),
    ("`fig_levelcurves`", "V = 0.7, 0.8, 0.99, exact limit cycle over them",
     "vdp_levelcurves.png", "vdp"),
    ("`fig_NNplot`", "the 16 x 40 tanh network", "ne39_recipe_network.png", "ne39_recipe"),
    ("`fig:NE-39`", "New England 39-bus one-line diagram", "ne39_topology.png", "ne39_ivalues"),
    ("`fig_Ix_powersystem`", "NE39 I-values with the gap", "ne39_ivalues.png", "ne39_ivalues"),
    ("`fig_V_hist`", "V over the training set", "ne39_recipe_V_histogram.png", "ne39_recipe"),
    ("`fig_err_hist`", "histogram and box plot of V_NN - V", "ne39_recipe_error_hist_box.png",
     "ne39_recipe"),
    ("`fig_Pei`", "layered DAG of the swing equation", "ne39_dag_f.png", "dags"),
    ("`fig_z`", "layered DAG of the augmented system", "ne39_dag_augmented.png", "dags"),
)


def _paper_figures_table(metrics: Metrics) -> list[str]:
    out = ["| paper | what it shows | ours | stage |", "|---|---|---|---|"]
    for label, what, png, stage in PAPER_FIGURES:
        present = (metrics.folder.parent / png).is_file()
        if not present:
            metrics.missing.append(png)
        out.append(f"| {label} | {what} | [{png}]({png}) | `{stage}` |")
    return out


def _eval_rows(name: str, stage: str, paper: bool = False) -> tuple[Row, ...]:
    f = f"{name}/evaluate.json"
    ref = {"val_rmse": "2.0e-3", "val_p25": "-0.00073", "val_p75": "0.00086",
           "val_max_abs": "0.0445"} if paper else {}
    return (
        Row(f"`{name}` validation RMSE ({stage})", f, "val_rmse", ".4f", ref.get("val_rmse", "")),
        Row(f"`{name}` p25 / p75 of V_NN - V", f, "val_p25|val_p75", ".5f",
            f"{ref['val_p25']} / {ref['val_p75']}" if ref else ""),
        Row(f"`{name}` max abs error", f, "val_max_abs", ".4f", ref.get("val_max_abs", "")),
        Row(f"`{name}` false stable at the verdict level", f, "val_verdict_false_stable_rate",
            ".2%"),
        Row(f"`{name}` false unstable at the verdict level", f,
            "val_verdict_false_unstable_rate", ".2%"),
        Row("... validation states outside the model's region (called unstable) / all", f,
            "val_verdict_n_outside_region|val_verdict_n"),
    )


def _cert_rows(file: str, model: str) -> tuple[Row, ...]:
    return (
        Row(f"`{model}` certified level c (95 %, epsilon 1 %)", file, "level", ".4f"),
        Row("samples below c / unstable among them", file, "n_below|n_unstable_below"),
        Row("fraction of R below c", file, "fraction_of_region", ".1%"),
        Row("verdict V_NN < 0.99 on fresh samples: false stable", file,
            "verdict.false_stable_rate", ".2%"),
        Row("... false unstable", file, "verdict.false_unstable_rate", ".2%"),
    )


def _cct_rows(name: str) -> tuple[Row, ...]:
    f = f"{name}/cct.json"
    return (
        Row("cases by Algorithm 1 (zubov) / within 3 ms of time domain", f,
            "zubov_cases|zubov_within_3ms"),
        Row("zubov max error (ms)", f, "zubov_max_error_ms", ".3g"),
        Row("cases by V_NN (nn) / within 20 ms", f, "nn_cases|nn_within_20ms"),
        Row("nn max error (ms)", f, "nn_max_error_ms", ".3g"),
        Row("seconds per CCT: time domain", f, "seconds_per_cct_time_domain", ".3g"),
        Row("seconds per CCT: zubov", f, "seconds_per_cct_zubov", ".3g"),
        Row("seconds per CCT: nn, all cases in one call", f, "seconds_per_cct_nn_batch", ".3g"),
        Row("time domain / nn (batch)", f, "ratio_time_domain_to_nn_batch", ",.0f"),
    )


SECTIONS: tuple[Section, ...] = (
    Section("The paper's figures and ours",
            "Every figure is a dvc stage output; the numbers behind it are in the sections below.",
            table=_paper_figures_table),
    Section(
        "Example 1: reversed van der Pol",
        "Algorithm 1 on uniform samples of [-3, 3]^2 (stage `vdp`), the level curves of V on a "
        "grid checked against the exact boundary (the unstable limit cycle), V_NN (stage "
        "`vdp_nn`, shipped as `models/vdp`) and its certificates (`certify_vdp_formal`, "
        "`certify_vdp`).",
        (
            Row("samples", "vdp/ivalues.json", "n_samples"),
            Row("stable fraction", "vdp/ivalues.json", "stable_fraction", ".1%"),
            Row("largest converged I (the cluster's end)", "vdp/ivalues.json", "max_I_converged",
                ".4g", "any M > 80 leaves a gap"),
            Row("M used / suggested from the gap", "vdp/ivalues.json", "M|suggested_M", "g",
                "200 / -"),
            Row("seconds per V(x)", "vdp/ivalues.json", "seconds_per_point", ".2g",
                "0.03 (MATLAB ode45)"),
            Row("grid points farther than the margin from the cycle / misclassified",
                "vdp/levelcurves.json", "n_checked|n_misclassified"),
            *_eval_rows("vdp", "vdp_nn"),
            Row("formally certified level c", "vdp/certificate.json", "level", ".4f"),
            Row("{V_NN <= c}: fraction of the DOA's area", "vdp/certificate.json",
                "certified_fraction_of_doa", ".2%", "LyZNet (dReal): 94.78 %"),
            *_cert_rows("vdp/certificate_statistical.json", "models/vdp"),
        ),
        ("vdp_ivalues.png", "vdp_levelcurves.png", "vdp_levelcurves_nn.png",
         "vdp_certificate.png"),
    ),
    *(Section(
        f"LyZNet's {title}: a system from its equations",
        f"`conf/system/{name}.yaml` (`ExpressionSystem`) on LyZNet's own domain {box}: "
        f"Algorithm 1 (stage `{name}`), V_NN (`{name}_nn`, shipped as `models/{name}`) and its "
        f"formal certificate (a stage `certify_{name}_formal` once the proof closes; "
        f"`conf/experiment/{name}.yaml` says where it stops). The DOA's area inside the box is "
        "measured by Algorithm 1 labels on a 401 x 401 grid (`certify.formal.doa_area`; error: "
        "half the area of the cells the boundary crosses, and the 200 x 200 grid's difference); "
        "LyZNet's number is the fraction of the same DOA inside the same box.",
        (
            Row("samples", f"{name}/ivalues.json", "n_samples"),
            Row("stable fraction", f"{name}/ivalues.json", "stable_fraction", ".1%"),
            Row("largest converged I (the cluster's end)", f"{name}/ivalues.json",
                "max_I_converged", ".4g"),
            Row("M used / suggested from the gap", f"{name}/ivalues.json", "M|suggested_M", "g"),
            *_eval_rows(name, f"{name}_nn"),
            Row("DOA area inside the box (401 x 401 grid)", f"{name}/certificate.json",
                "doa_area.area", ".4f"),
            Row("... stated error / 200 x 200 grid's difference", f"{name}/certificate.json",
                "doa_area.error|doa_area.coarse_difference", ".2g"),
            Row("formally certified level c", f"{name}/certificate.json", "level", ".4f"),
            Row("{V_NN <= c}: fraction of the DOA's area inside the box",
                f"{name}/certificate.json", "certified_fraction_of_doa", ".2%",
                f"LyZNet (dReal): {lyznet}"),
        ),
        (f"{name}_ivalues.png", f"{name}_levelcurves.png", f"{name}_certificate.png"),
    ) for name, title, box, lyznet in (
        ("two_machine", "two-machine power system", "[-2, 3] x [-3, 1.5]", "82.34 %"),
        ("vdp_mu3", "reversed van der Pol, mu = 3", "[-3, 3] x [-6, 6]", "85.21 %"),
    )),
    Section(
        "New England 39-bus system: Algorithm 1",
        "Uniform samples of R at the configured damping (stage `ne39_ivalues`), and the "
        "stable fraction of R against the damping D, which the paper leaves open "
        "(`ne39_damping`).",
        (
            Row("samples", "ne39/ivalues.json", "n_samples"),
            Row("stable fraction", "ne39/ivalues.json", "stable_fraction", ".1%", "~92 % (implied)"),
            Row("largest converged I", "ne39/ivalues.json", "max_I_converged", ".4g"),
            Row("M used / suggested from the gap", "ne39/ivalues.json", "M|suggested_M", "g",
                "250 / -"),
            Row("seconds per V(x)", "ne39/ivalues.json", "seconds_per_point", ".2g"),
        ),
        ("ne39_ivalues.png", "ne39_stable_fraction_vs_D.png"),
        table=_damping_table,
    ),
    Section(
        "New England 39-bus system: V_NN (Algorithm 2)",
        "The paper's recipe (`ne39_recipe`: one 16 x 40 tanh regressor), our resync model "
        "(`ne39`, `models/ne39`), the no-slip model (`ne39_noslip`, `models/ne39_noslip`) and "
        "the models trained with fault-on states (`ne39_transient`, `ne39_transient_holdout`), "
        "each on its own validation set; then the statistical certificates (`certify_ne39`, "
        "`certify_ne39_noslip`, on fresh uniform samples of R).",
        (
            *_eval_rows("ne39_recipe", "ne39_recipe", paper=True),
            *_eval_rows("ne39", "ne39"),
            *_eval_rows("ne39_noslip", "ne39_noslip"),
            *_eval_rows("ne39_transient", "ne39_transient"),
            *_cert_rows("ne39/certificate.json", "models/ne39"),
            *_cert_rows("ne39_noslip/certificate.json", "models/ne39_noslip"),
        ),
        ("ne39_recipe_error_hist_box.png", "ne39_error_hist_box.png", "ne39_certificate.png",
         "ne39_noslip_certificate.png"),
    ),
    Section(
        "Critical clearing times of NE39 faults",
        "Bolted three-phase faults, with and without a line trip, each CCT by time-domain "
        "simulation (scipy DOP853, the reference), by Algorithm 1 (zubov) and by V_NN along the "
        "fault-on trajectory (nn, `models/ne39_transient`); stage `ne39_cct`, and "
        "`ne39_cct_holdout` for faults the model never saw.",
        _cct_rows("ne39_cct"),
        ("ne39_cct_bars.png", "ne39_cct_V.png"),
    ),
    Section(
        "Critical clearing times, held-out faults",
        "The same search with `models/ne39_transient_holdout` (stage `ne39_cct_holdout`).",
        _cct_rows("ne39_cct_holdout"),
        ("ne39_cct_holdout_bars.png",),
    ),
    Section(
        "Critical clearing times of WECC faults, beside ANDES",
        "The same study on the 179-bus, 29-machine WECC case (stage `wecc_cct`): bolted faults "
        "at the buses of the ANDES check, without a trip and with a branch opened at clearing; "
        "nn by `models/wecc`, the no-slip model of the scaling study, trained on R only (the "
        "states at clearing leave R, and outside it V_NN counts them unstable). ANDES's own "
        "seconds per CCT (its time-domain simulation of the case file, stage "
        "`wecc_andes_check`: its bracketed search / a plain bisection) on the faults it has.",
        (
            *_cct_rows("wecc_cct"),
            Row("faults ANDES has / largest ANDES - time domain gap (ms)", "wecc_cct/cct.json",
                "andes_cases|andes_max_diff_ms_to_time_domain", ".3g"),
            Row("seconds per CCT: ANDES search / plain bisection", "wecc_cct/cct.json",
                "seconds_per_cct_andes|seconds_per_cct_andes_bisection", ".3g",
                "about 80 s by bisection (issue 24)"),
            Row("ANDES / nn, one case a call (search / bisection)", "wecc_cct/cct.json",
                "ratio_andes_to_nn|ratio_andes_bisection_to_nn", ",.0f", ">= 10,000x (issue 24)"),
            Row("ANDES / nn, all cases in one call (search / bisection)", "wecc_cct/cct.json",
                "ratio_andes_to_nn_batch|ratio_andes_bisection_to_nn_batch", ",.0f",
                ">= 10,000x (issue 24)"),
            Row("ANDES / zubov (search / bisection)", "wecc_cct/cct.json",
                "ratio_andes_to_zubov|ratio_andes_bisection_to_zubov", ",.0f"),
        ),
        ("wecc_cct_bars.png", "wecc_cct_V.png"),
    ),
    Section(
        "Ablations",
        "The recipe-like setting (one regressor, `angle_trig` inputs), one setting varied at a "
        "time (stages `ablation_*`, summary `ablations_summary`; what each sweep varies: "
        "`experiments/ablations/README.md`).",
        table=_ablation_table,
    ),
    Section("Studies of NE39's Algorithm 2", "Questions the paper leaves open (stages `study_*`).",
            table=_studies_table),
    Section(
        "Theorem 3 put to the test: V_NN's error against machines and neurons",
        "Stage `scaling` (`python -m zubov_exp.studies.scaling`): six grids (m = 3 to 48) in the "
        "no-slip notion and NE39 in resync, R per machine as NE39's, Algorithm 1 labels, one "
        "recipe (depth 2, widths 8 to 128, a fixed number of epochs) on two nested training "
        "budgets, scored on fresh validation trajectories (false stable / unstable at V_NN "
        "level 0.99 on its uniform samples). Theorem 3 bounds the best network's error by "
        "(C1 m^2 + C2) m / sqrt(n): slope at most 3 in log m, -1/2 in log n. The shipped "
        "29-machine model `models/wecc` and its statistical certificate (`certify_wecc`). "
        "What the data support: `experiments/scaling/README.md`.",
        (
            Row("log-log slope in m at the widest network / 95 % interval", "scaling/scaling.json",
                "fits.m.slope|fits.m.ci95", ".2f", "<= 3 (Theorem 3)"),
            Row("power law against exponential: AIC(exp) - AIC(power) / verdict",
                "scaling/scaling.json", "fits.m.delta_aic|fits.m.verdict", ".2f"),
            Row("log-log slope in n (shipped grid) / 95 % interval", "scaling/scaling.json",
                "fits.n_neurons.slope|fits.n_neurons.ci95", ".2f", "-1/2 (Theorem 3)"),
            *_cert_rows("wecc/certificate.json", "models/wecc"),
        ),
        ("scaling_vs_m.png", "scaling_vs_neurons.png"),
        table=_scaling_table,
    ),
)


def render(metrics_dir: Path) -> str:
    """The document for the metrics under ``metrics_dir``."""
    return _render(Metrics(metrics_dir))


def files_read(metrics_dir: Path) -> list[str]:
    """The metrics files the document reads (relative to ``metrics_dir``): the stage's deps."""
    metrics = Metrics(metrics_dir)
    _render(metrics)
    return sorted(f for f, data in metrics._cache.items() if data is not None)


def _render(metrics: Metrics) -> str:
    lines = ["# Results", "",
             "Written by the dvc stage `results` (`python -m zubov_exp.studies.results`) from the "
             "metrics JSON under `paper_figures/metrics/`; do not edit by hand. Each value names "
             "its file and key. Measured on 2 CPU cores; `dvc repro` rebuilds every one.", ""]
    for sec in SECTIONS:
        lines += [f"## {sec.title}", "", sec.text, ""]
        if sec.rows:
            lines += rows_table(metrics, sec.rows) + [""]
        if sec.table is not None:
            lines += sec.table(metrics) + [""]
        figures = [f for f in sec.figures if (metrics.folder.parent / f).is_file()]
        metrics.missing += [f for f in sec.figures if f not in figures]
        if figures:
            lines += [" ".join(f"[{f}]({f})" for f in figures), ""]
    if metrics.missing:
        lines += ["## Not yet measured", ""] + [f"- {m}" for m in sorted(set(metrics.missing))] + [""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from zubov_exp.profile import refuse_without_small_form

    refuse_without_small_form()
    ap = argparse.ArgumentParser(prog="python -m zubov_exp.studies.results",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--metrics", type=Path, default=REPO_ROOT / "paper_figures" / "metrics")
    ap.add_argument("--out", type=Path, default=REPO_ROOT / "paper_figures" / "RESULTS.md")
    args = ap.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(render(args.metrics))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
