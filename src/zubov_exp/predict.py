"""Evaluate a saved model on new states: ``python -m zubov_exp.predict MODEL INPUT [--out FILE]``.

``INPUT`` is a ``.npy`` array or a ``.csv`` file of shape (N, dim). A CSV may start with a
header row of state names: it is matched against the model's ``state_names`` (the system's),
and its columns are reordered when it names them in another order; unknown or missing names
are an error. Prints, or writes to ``--out`` (CSV), ``V_NN`` and the verdict ``V_NN < level``
(1 = inside the DOA) per row. Bad input (an empty file, a non-numeric cell, a wrong column
count, NaN or inf) ends with one line on stderr and exit code 2; output cut short by a
closed pipe (``... | head -1``) with one line and exit code 1.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

PROG = "python -m zubov_exp.predict"
USER_ERROR = 2
BROKEN_PIPE = 1


def _number(cell: str) -> float | None:
    try:
        return float(cell)
    except ValueError:
        return None


def _columns(header: list[str], names: Sequence[str], path: Path) -> list[int]:
    """Column index of each state in ``names``, from a CSV header; raises ``ValueError``."""
    header = [h.strip() for h in header]
    unknown = [h for h in header if h not in names]
    missing = [n for n in names if n not in header]
    dup = sorted({h for h in header if header.count(h) > 1})
    if unknown or missing or dup:
        parts = ([f"unknown column(s) {unknown}"] if unknown else []) + (
            [f"missing state(s) {missing}"] if missing else []) + (
            [f"repeated column(s) {dup}"] if dup else [])
        raise ValueError(f"{path}: header {', '.join(parts)}; expected the states {list(names)} "
                         "(in any order)")
    return [header.index(n) for n in names]


def read_csv(path: Path, names: Sequence[str]) -> np.ndarray:
    """States from a CSV (optional header of state names), shape (N, len(names))."""
    with open(path, newline="") as fh:
        rows = [(i, r) for i, r in enumerate(csv.reader(fh), 1) if any(c.strip() for c in r)]
    if not rows:
        raise ValueError(f"{path} holds no states (empty file); expected rows of {len(names)} "
                         f"numbers {list(names)}")
    order = list(range(len(names)))
    if any(_number(c) is None for c in rows[0][1]):
        order = _columns(rows[0][1], names, path)
        rows = rows[1:]
        if not rows:
            raise ValueError(f"{path} has a header but no rows of states")
    x = np.empty((len(rows), len(names)))
    for k, (line, cells) in enumerate(rows):
        if len(cells) != len(names):
            raise ValueError(f"{path}, line {line}: {len(cells)} values, expected {len(names)} "
                             f"(the states {list(names)})")
        for j, col in enumerate(order):
            v = _number(cells[col])
            if v is None:
                raise ValueError(f"{path}, line {line}: {cells[col].strip()!r} ({names[j]}) is not a number")
            if not np.isfinite(v):
                raise ValueError(f"{path}, line {line}: {names[j]} is {cells[col].strip()}; "
                                 "states must be finite")
            x[k, j] = v
    return x


def read_states(path: Path, names: Sequence[str]) -> np.ndarray:
    """States from ``.npy`` or ``.csv``, checked against ``names``; raises ``ValueError``."""
    if path.suffix == ".csv":
        return read_csv(path, names)
    if path.suffix == ".npy":
        try:
            x = np.load(path, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise ValueError(f"{path} is not a readable .npy array ({exc})") from None
        if x.ndim == 1 and x.size == len(names):
            x = x[None, :]
        if x.ndim != 2 or x.shape[1] != len(names) or len(x) == 0:
            raise ValueError(f"{path} has shape {x.shape}; expected (N, {len(names)}) with N >= 1 "
                             f"(the states {list(names)})")
        if not np.issubdtype(x.dtype, np.number):
            raise ValueError(f"{path} holds {x.dtype} values; expected numbers")
        bad = np.argwhere(~np.isfinite(x))
        if len(bad):
            i, j = map(int, bad[0])
            raise ValueError(f"{path}: row {i}, {names[j]} is {x[i, j]}; states must be finite")
        return x.astype(np.float64)
    raise ValueError(f"input must be a .npy or .csv file, got {path}")


def state_names(model) -> list[str]:
    names = getattr(model, "state_names", None)
    if names is None:  # a classifier + regressor pair: the regressor's
        names = model.regressor.state_names
    return list(names)


def _write(rows: np.ndarray, out) -> None:
    np.savetxt(out, rows, delimiter=",", header="V_nn,inside_doa", comments="", fmt=["%.8g", "%d"])


def main(argv: list[str] | None = None) -> int:
    from zubov_exp.models import load_model
    from zubov_exp.models.io import DEFAULT_LEVEL

    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("model", type=Path, help="model folder (e.g. models/ne39)")
    ap.add_argument("input", type=Path, help="states, .npy or .csv, shape (N, dim)")
    ap.add_argument("--out", type=Path, default=None, help="CSV to write (default: stdout)")
    ap.add_argument("--level", type=float, default=DEFAULT_LEVEL, help="stable if V_NN < level")
    args = ap.parse_args(argv)
    try:
        model = load_model(args.model)
        x = read_states(args.input, state_names(model))
        V = model(x)
        inside = model.predict_doa(x, level=args.level)
    except (ValueError, OSError, csv.Error) as exc:
        print(f"{PROG}: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return USER_ERROR
    rows = np.column_stack([V, inside.astype(int)])
    if args.out is not None:
        _write(rows, args.out)
        return 0
    try:
        _write(rows, sys.stdout)
        sys.stdout.flush()
    except BrokenPipeError:
        # the reader went away (`| head`): say so once, and keep Python's exit flush quiet
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        print(f"{PROG}: output closed early (broken pipe): not all of the {len(rows)} rows were written",
              file=sys.stderr)
        return BROKEN_PIPE
    return 0


if __name__ == "__main__":
    sys.exit(main())
