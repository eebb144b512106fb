"""Summarise the damping sweep: stable fraction of R against D (NE39, M = 250, alpha = 0.08).

``python -m zubov_exp.studies.summarize_damping [--figures DIR]`` (the second command of stage
``ne39_damping``) reads ``paper_figures/metrics/ne39_D*/ivalues.json`` written by
``python -m zubov_exp -m +experiment=ne39_damping system.D=...`` and writes
``paper_figures/ne39_stable_fraction_vs_D.png`` and ``paper_figures/metrics/ne39_damping.json``.
The error bars are binomial 95 % intervals (Wilson).
"""

from __future__ import annotations

import argparse
import json
import math
import re
from pathlib import Path

from zubov_exp.plotting.style import new_figure, save
from zubov_exp.profile import figures_root, output_path

PAPER_IMPLIED = 5523 / 6000  # NOTES.md: 6,000 trajectories, |S_train| = 28,092 with 4 extra points


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return c - h, c + h


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--figures", type=Path, default=figures_root(),
                        help="folder with metrics/ne39_D*/ (the app's paths.figures; default "
                             "paper_figures, the small profile's outputs/small/paper_figures)")
    figs = output_path(parser.parse_args(argv).figures)
    rows = []
    for path in sorted((figs / "metrics").glob("ne39_D*/ivalues.json")):
        D = float(re.match(r"ne39_D(.+)", path.parent.name).group(1))
        m = json.loads(path.read_text())
        lo, hi = wilson(m["n_converged"], m["n_samples"])
        rows.append({"D": D, "n": m["n_samples"], "stable_fraction": m["stable_fraction"],
                     "ci95_low": lo, "ci95_high": hi, "suggested_M": m["suggested_M"],
                     "seconds_per_point": m["seconds_per_point"]})
    if not rows:
        raise SystemExit("no sweep results: run the ne39_damping multirun first")
    rows.sort(key=lambda r: r["D"])
    fig, ax = new_figure()
    D = [r["D"] for r in rows]
    p = [r["stable_fraction"] for r in rows]
    err = [[r["stable_fraction"] - r["ci95_low"] for r in rows],
           [r["ci95_high"] - r["stable_fraction"] for r in rows]]
    ax.errorbar(D, p, yerr=err, marker="o", capsize=3, label="Algorithm 1, batched solver")
    ax.axhline(PAPER_IMPLIED, color="C3", ls="--", label=f"paper's implied {PAPER_IMPLIED:.1%}")
    ax.set(xlabel="damping D (pu, all machines)", ylabel="stable fraction of R",
           title=f"NE39: stable fraction of R vs damping (N = {rows[0]['n']} per point)")
    ax.legend()
    save(fig, figs / "ne39_stable_fraction_vs_D.png")
    out = {"paper_implied": PAPER_IMPLIED, "rows": rows}
    (figs / "metrics" / "ne39_damping.json").write_text(json.dumps(out, indent=2) + "\n")
    for r in rows:
        print(f"D = {r['D']:6g}: stable {r['stable_fraction']:.4f} "
              f"[{r['ci95_low']:.4f}, {r['ci95_high']:.4f}]  (N = {r['n']})")
    return out


if __name__ == "__main__":
    main()
