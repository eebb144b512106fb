"""Input checks shared by the solvers (through :class:`System`) and the trained models."""

from __future__ import annotations

import math
import numbers
from typing import Any, Sequence

import numpy as np


def require_positive(label: str, value: Any, error: type[Exception] = ValueError,
                     note: str = "") -> None:
    """Raise ``error`` unless ``value`` is a positive finite real number; the message names
    ``label`` and the value (``note`` is added after the rule, e.g. what None means)."""
    if not isinstance(value, numbers.Real) or not math.isfinite(value) or value <= 0:
        raise error(f"{label} must be a positive finite number{note}, got {value!r}")


def choices_text(choices) -> str:
    """``'a' or 'b'`` / ``'a', 'b' or 'c'``: the accepted names, for an error message."""
    names = [repr(c) for c in choices]
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"


def state_batch(x: Any, dim: int, names: Sequence[str], what: str, owner: str) -> np.ndarray:
    """``x`` as a float64 ``(N, dim)`` array; a single state ``(dim,)`` becomes ``(1, dim)``.

    Raises ``ValueError`` naming the bad shape (and ``owner``, e.g. the system) or the first
    non-finite entry with its row and state name.
    """
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != dim:
        raise ValueError(
            f"{what} must have shape (N, {dim}) or ({dim},) for {owner} (state {list(names)}), "
            f"got shape {tuple(np.shape(x))}"
        )
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = map(int, np.argwhere(bad)[0])
        raise ValueError(
            f"{what} must be finite; row {i}, state '{names[j]}' is {arr[i, j]} "
            f"({int(bad.any(axis=1).sum())} non-finite rows in all)"
        )
    return arr
