"""Does the classical transient energy separate stable from unstable samples of R?

``python -m zubov_exp.studies.energy_feature`` (stage ``study_energy_feature``) computes, on
the validation set's
6,000 uniform samples, the energy function of the swing equations

    E = sum_i M_i w_i^2 / 2 - sum_i P_i (d_i - d_i^s) - sum_{i<j} C_ij (cos d_ij - cos d_ij^s)
        + sum_{i<j} D_ij (d_i + d_j - d_i^s - d_j^s) / (d_ij - d_ij^s) (sin d_ij - sin d_ij^s)

(M_i = 2 H_i / omega_0, P_i = P_m,i - E_i^2 G_ii, C_ij = E_i E_j B_ij, D_ij = E_i E_j G_ij; the
last sum is the usual linear-path approximation of the path-dependent transfer-conductance
terms), with and without them and in the raw or the centre-of-inertia frame, and prints the ROC
AUC of E, of its kinetic part and of its potential part for the verdict V = 1. An AUC near 1
would make E an input worth adding to the classifier. Writes
``paper_figures/metrics/studies/energy_feature.json``.
"""

from __future__ import annotations

import numpy as np

from zubov_exp.studies.common import SYSTEM, load_sets, parser, roc_auc, uniform_samples, write_result
from zubov_exp.systems import load_system


def energy(system, x: np.ndarray, *, conductance: bool, coi: bool) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential parts of the transient energy at the rows of ``x``."""
    w0, d0 = system.omega0, system.delta0
    Mi = 2.0 * system.H / w0
    w, d = x[:, 0::2] - w0, x[:, 1::2]
    if coi:
        w = w - (Mi * w).sum(1, keepdims=True) / Mi.sum()
        d = d - (Mi * (d - d0)).sum(1, keepdims=True) / Mi.sum()
    kinetic = 0.5 * (Mi * w**2).sum(1)
    EE = system.E[:, None] * system.E[None, :]
    i, j = np.triu_indices(len(Mi), 1)
    dij, dij0 = d[:, i] - d[:, j], d0[i] - d0[j]
    P = system.Pm - system.E**2 * np.diag(system.G)
    potential = -(P * (d - d0)).sum(1) - (EE[i, j] * system.B[i, j] * (np.cos(dij) - np.cos(dij0))).sum(1)
    if conductance:
        step = dij - dij0
        safe = np.where(np.abs(step) > 1e-9, step, 1.0)
        ratio = np.where(np.abs(step) > 1e-9, (d[:, i] + d[:, j] - d0[i] - d0[j]) / safe, 1.0)
        potential += (EE[i, j] * system.G[i, j] * ratio * (np.sin(dij) - np.sin(dij0))).sum(1)
    return kinetic, potential


def main(argv: list[str] | None = None) -> list[dict]:
    args = parser(__doc__).parse_args(argv)
    va, = load_sets(args, "val")
    x, unstable = uniform_samples(va)
    system = load_system(SYSTEM)
    rows = []
    for conductance in (False, True):
        for coi in (False, True):
            kin, pot = energy(system, x, conductance=conductance, coi=coi)
            auc = {name: roc_auc(v[unstable], v[~unstable])
                   for name, v in (("energy", kin + pot), ("kinetic", kin), ("potential", pot))}
            rows.append({"conductance_terms": conductance, "coi_frame": coi, "auc": auc})
    write_result(args, "energy_feature", rows)
    return rows


if __name__ == "__main__":
    main()
