"""The states at clearing at the time-domain CCT of each no-trip case of ne39_cct.

``python experiments/ne39_transient/fault_on_speeds.py`` prints, per generator-bus fault,
the CCT (from ``paper_figures/metrics/ne39_cct/cct_cases.json``), the speed deviation of the
faulted machine and the range of the others' (rad/s), the largest common angle drift (rad,
the COI angle's) and whether the state lies inside ``models/ne39_noslip``'s box R.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import zubov_exp as zx
from zubov_exp.systems.ne39 import GEN_BUSES, OMEGA0, coi_angle
from zubov_exp.systems.ne39_fault import simulate_fault

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    table = json.loads((ROOT / "paper_figures/metrics/ne39_cct/cct_cases.json").read_text())
    cct = {r["bus"]: r["time_domain"]["cct"] for r in table["cases"] if r["tripped_line"] is None}
    system = zx.load_system("ne39")
    box = system.region
    print("| fault at bus | CCT (s) | faulted machine (rad/s) | others (rad/s) | COI angle drift (rad) | in R |")
    print("|---|---|---|---|---|---|")
    for k, bus in enumerate(GEN_BUSES):
        x = simulate_fault(system, bus, cct[bus])
        dw = x[0::2] - OMEGA0
        others = np.delete(dw, k)
        drift = coi_angle(x[1::2], system.H) - coi_angle(system.equilibrium[1::2], system.H)
        inside = bool(np.all((x >= box.low) & (x <= box.high)))
        print(f"| {bus} | {cct[bus]:.3f} | {dw[k]:.1f} | {others.min():.1f} to {others.max():.1f} "
              f"| {drift:.2f} | {'yes' if inside else 'no'} |")


if __name__ == "__main__":
    main()
