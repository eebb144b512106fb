"""paper_figures/RESULTS.md is written from the metrics JSON, so no number in it goes stale."""

import json

from zubov_exp.paths import REPO_ROOT
from zubov_exp.studies.results import fmt_value, main, render


def test_the_committed_document_is_what_the_metrics_give():
    """The stage `results` wrote it from the committed JSON: a hand edit or a metrics file
    changed without rerunning the stage fails here (rerun: dvc repro results)."""
    committed = (REPO_ROOT / "paper_figures" / "RESULTS.md").read_text()
    assert committed == render(REPO_ROOT / "paper_figures" / "metrics")


def test_values_come_from_the_json_and_missing_ones_are_listed(tmp_path):
    metrics = tmp_path / "metrics"
    (metrics / "vdp").mkdir(parents=True)
    (metrics / "vdp" / "ivalues.json").write_text(json.dumps(
        {"n_samples": 1234, "stable_fraction": 0.4321, "M": 200.0, "suggested_M": 77.0}))
    (metrics / "vdp" / "certificate.json").write_text(json.dumps(
        {"level": 0.87654321, "certified_fraction_of_doa": 0.9612}))
    out = tmp_path / "RESULTS.md"
    assert main(["--metrics", str(metrics), "--out", str(out)]) == 0
    text = out.read_text()
    assert "| samples | 1,234 |" in text and "| stable fraction | 43.2% |" in text
    assert "| 200 / 77 | 200 / - |" in text  # M used / suggested, beside the paper's
    assert "96.12% | LyZNet (dReal): 94.78 %" in text
    assert "| formally certified level c | 0.8765 |" in text
    missing = text.split("## Not yet measured", 1)[1]
    assert "- vdp/ivalues.json: max_I_converged" in missing
    assert "- ablations.json" in missing and "vdp/ivalues.json: n_samples" not in missing


def test_cell_formats():
    assert [fmt_value(v) for v in (None, float("nan"), True, 12345, 0.000123456)] == \
        ["-", "-", "yes", "12,345", "0.0001235"]
    assert fmt_value(0.0421, ".1%") == "4.2%" and fmt_value([1.0, 2.5], "g") == "[1, 2.5]"


def test_the_results_stage_depends_on_every_file_it_reads():
    import yaml

    from zubov_exp.studies.results import files_read

    stage = yaml.safe_load((REPO_ROOT / "dvc.yaml").read_text())["stages"]["results"]
    metrics = sorted(d.removeprefix("paper_figures/metrics/") for d in stage["deps"]
                     if d.startswith("paper_figures/metrics/"))
    assert metrics == files_read(REPO_ROOT / "paper_figures" / "metrics")
    assert [o if isinstance(o, str) else next(iter(o)) for o in stage["outs"]] == \
        ["paper_figures/RESULTS.md"]
