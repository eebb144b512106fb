"""Evaluate a saved model on new states: ``python -m zubov_exp.predict MODEL INPUT [--out FILE]``.

``INPUT`` is a ``.npy`` array or a ``.csv`` file of shape (N, dim) (a header row of state
names is allowed in the CSV). Prints, or writes to ``--out`` (CSV), ``V_NN`` and the verdict
``V_NN < level`` (True = inside the DOA) per row.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def read_states(path: Path) -> np.ndarray:
    if path.suffix == ".npy":
        return np.load(path)
    if path.suffix == ".csv":
        with open(path) as fh:
            first = fh.readline()
        skip = 0 if all(_is_number(v) for v in first.strip().split(",")) else 1
        return np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2)
    raise ValueError(f"input must be a .npy or .csv file, got {path}")


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def main(argv: list[str] | None = None) -> int:
    from zubov_exp.models import load_model
    from zubov_exp.models.io import DEFAULT_LEVEL

    ap = argparse.ArgumentParser(prog="python -m zubov_exp.predict", description=__doc__.splitlines()[0])
    ap.add_argument("model", type=Path, help="model folder (e.g. models/ne39)")
    ap.add_argument("input", type=Path, help="states, .npy or .csv, shape (N, dim)")
    ap.add_argument("--out", type=Path, default=None, help="CSV to write (default: stdout)")
    ap.add_argument("--level", type=float, default=DEFAULT_LEVEL, help="stable if V_NN < level")
    args = ap.parse_args(argv)
    try:
        model = load_model(args.model)
        x = read_states(args.input)
        V = model(x)
        inside = model.predict_doa(x, level=args.level)
    except (ValueError, FileNotFoundError) as exc:
        print(f"zubov_exp.predict: error: {exc}", file=sys.stderr)
        return 2
    rows = np.column_stack([V, inside.astype(int)])
    header = "V_nn,inside_doa"
    if args.out is None:
        np.savetxt(sys.stdout, rows, delimiter=",", header=header, comments="", fmt=["%.8g", "%d"])
    else:
        np.savetxt(args.out, rows, delimiter=",", header=header, comments="", fmt=["%.8g", "%d"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
