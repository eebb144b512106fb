"""What a row of an Algorithm 2 data set is (its ``kind`` column): the one list that the data
builders, the metrics, the app and the tests read."""

from __future__ import annotations

from enum import IntEnum


class PointKind(IntEnum):
    """The ``kind`` of a labelled point (stored as int8)."""

    #: a sample of S_0, labelled by Algorithm 1
    SAMPLE = 0
    #: a point along a stable trajectory, labelled exactly by ``I(x(t)) = I(x) - z(t)``
    STABLE_TRAJ = 1
    #: a point along an unstable trajectory (label 1: the complement of the DOA is invariant)
    UNSTABLE_TRAJ = 2
    #: a state evaluated by the bisection between a stable and an unstable sample
    BOUNDARY = 3
