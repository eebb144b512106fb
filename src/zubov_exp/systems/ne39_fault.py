"""Three-phase bus faults on the New England 39-bus system (classical model).

The fault code is that of every grid (:mod:`zubov_exp.systems.grid`: a bolted fault at bus
``k`` deletes the bus before the one Kron reduction, :func:`~zubov_exp.systems.grid.kron_reduce`;
a tripped branch takes its stamp out of the bus block); this module keeps NE39's names:
:func:`switched_admittance` and :func:`branch_admittance` of NE39's network without a system
argument, and the functions of :mod:`zubov_exp.systems.grid` that take the system.
"""

from __future__ import annotations

import numpy as np

from zubov_exp.systems.grid import (  # noqa: F401
    branch_stamp,
    check_bus,
    check_no_island,
    fault_networks,
    fault_on_trajectory,
    find_branch,
    kron_reduce,
    simulate_fault,
)
from zubov_exp.systems.ne39 import build_network

_check_bus = check_bus


def branch_admittance(index: int) -> np.ndarray:
    """The (39, 39) stamp of branch ``index`` (row of ``case39``'s branch table) in ``Y_bus``
    (:func:`~zubov_exp.systems.grid.branch_stamp`)."""
    return branch_stamp(build_network(), int(index))


def switched_admittance(faulted_bus: int | None = None,
                        tripped_branch: int | None = None) -> np.ndarray:
    """Reduced admittance among NE39's 10 internal EMFs with a bus shorted and/or a branch
    out (:func:`~zubov_exp.systems.grid.kron_reduce`; cached, read-only). ``faulted_bus`` is
    a bus number, ``tripped_branch`` a row of the branch table (:func:`find_branch`)."""
    return kron_reduce(build_network(), faulted_bus, tripped_branch)


def fault_on_params(system, bus: int) -> dict:
    """Swing parameters of ``system`` with bus ``bus`` shorted to ground."""
    return system.fault_on_params(int(bus))
