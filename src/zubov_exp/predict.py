"""Evaluate a saved model on new states: ``python -m zubov_exp.predict MODEL INPUT [--out FILE]``.

``INPUT`` is a ``.npy`` array or a ``.csv`` file of shape (N, dim). A CSV's values are
separated by commas, semicolons, or spaces and/or tabs (``np.savetxt``'s default), told by
its first line; a line that separates them otherwise is an error. A CSV may start with a
header row of state names (also ``# x1 x2``, as ``np.savetxt(..., header=...)`` writes it):
it is matched against the model's ``state_names`` (the system's), and its columns are
reordered when it names them in another order; unknown or missing names are an error.
Prints, or writes to ``--out`` (CSV), per row ``V_nn`` (the network's value, extrapolated
outside its region), the verdict ``inside_doa`` (1 = inside the DOA: ``V_NN < level`` and the
state in the model's region, ``model.predict_doa``) and ``in_region`` (1 = inside the box the
model was trained on; outside it the verdict is 0 unless ``--outside extrapolate``, and
``--outside raise`` refuses such rows). Two lines on stderr say which level was used and why
(``given`` by ``--level``, ``certified`` by the certificate attached to the model, or the
``default`` 0.99) and how many rows lie outside the region. Bad input (an empty file, a
non-numeric cell, a wrong column count, a line separated otherwise than the first, NaN or
inf) ends with one line on stderr and exit code 2; output cut short by a closed pipe
(``... | head -1``) with one line more and exit code 1.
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


#: The separators a CSV may use (``None``: runs of spaces and/or tabs), and their names.
SEPARATORS = {",": "comma", ";": "semicolon", None: "space"}
_PLURAL = {",": "commas", ";": "semicolons"}


def _separator(line: str) -> str | None | bool:
    """The separator of one line: ``","`` or ``";"`` when it holds one of them, ``None``
    (whitespace) when it holds neither but two or more values, ``False`` when it holds a
    single value (which any separator reads); raises ``ValueError`` when it holds both
    commas and semicolons."""
    hard = [d for d in ",;" if d in line]
    if len(hard) > 1:
        raise ValueError("commas and semicolons in one line (decimal commas?); expected "
                         "values separated by one of comma, semicolon or spaces/tabs, "
                         "with a decimal point")
    if hard:
        return hard[0]
    return None if len(line.split()) > 1 else False


def _spaces(text: str) -> str:
    return "tabs" if "\t" in text.strip() else "spaces"


def _cells(line: str, sep: str | None, where: str, first: int) -> list[str]:
    """The values of ``line`` separated by ``sep``, the file's separator (told by line
    ``first``); raises ``ValueError`` where the line separates its values otherwise (another
    separator, or numbers separated by spaces inside a value)."""
    try:
        own = _separator(line)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    if own is not False and own != sep:
        found = _PLURAL[own] if own is not None else _spaces(line)
        raise ValueError(f"{where}: expected {SEPARATORS[sep]}-separated values (as in line "
                         f"{first}), found {found}")
    if sep is None:
        return line.split()
    cells = next(csv.reader([line], delimiter=sep))
    for c in cells:
        parts = c.split()
        if len(parts) > 1 and all(_number(p) is not None for p in parts):
            raise ValueError(f"{where}: expected {SEPARATORS[sep]}-separated values (as in "
                             f"line {first}), found {_spaces(c)} between the numbers "
                             f"{c.strip()!r}")
    return cells


def _file_separator(line: str, path: Path, n: int) -> str | None:
    """The separator told by ``line`` (line ``n`` of ``path``): a single value reads as
    comma-separated."""
    try:
        sep = _separator(line)
    except ValueError as exc:
        raise ValueError(f"{path}, line {n}: {exc}") from None
    return "," if sep is False else sep


def read_csv(path: Path, names: Sequence[str]) -> np.ndarray:
    """States from a CSV (optional header of state names), shape (N, len(names)); the
    separator (comma, semicolon, or spaces/tabs) is the first line's, and every line must
    use it (but a ``#`` header line, which ``np.savetxt`` writes from free text: the
    separator is then the next line's)."""
    with open(path, newline="") as fh:
        lines = [(i, ln.rstrip("\r\n")) for i, ln in enumerate(fh, 1) if ln.strip()]
    if not lines:
        raise ValueError(f"{path} holds no states (empty file); expected rows of {len(names)} "
                         f"numbers {list(names)}")
    order = list(range(len(names)))
    head = None
    if lines[0][1].lstrip().startswith("#"):
        # np.savetxt's header ("# x1 x2"): free text, with a separator of its own
        n, text = lines.pop(0)
        head = _cells(text.lstrip()[1:], _file_separator(text.lstrip()[1:], path, n),
                      f"{path}, line {n}", n)
        if not lines:
            raise ValueError(f"{path} has a header but no rows of states")
    first = lines[0][0]
    sep = _file_separator(lines[0][1], path, first)
    if head is None:
        cells = _cells(lines[0][1], sep, f"{path}, line {first}", first)
        if any(_number(c) is None for c in cells):
            head = cells
            lines = lines[1:]
            if not lines:
                raise ValueError(f"{path} has a header but no rows of states")
    if head is not None:
        order = _columns(head, names, path)
    x = np.empty((len(lines), len(names)))
    for k, (line, text) in enumerate(lines):
        cells = _cells(text, sep, f"{path}, line {line}", first)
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


HEADER = "V_nn,inside_doa,in_region"


def _write(rows: np.ndarray, out) -> None:
    np.savetxt(out, rows, delimiter=",", header=HEADER, comments="", fmt=["%.8g", "%d", "%d"])


def level_line(model, level: float, why: str) -> str:
    """The stderr line naming the verdict level and where it came from."""
    if why == "given":
        return f"{PROG}: level {level:.6g} (given: --level)"
    if why == "certified":
        cert = model.certificate
        return (f"{PROG}: level {level:.6g} (certified: {cert.get('kind', '?')} certificate "
                f"{cert.get('path', '?')}; --level overrides)")
    return (f"{PROG}: level {level:.6g} (default: no certificate attached to the model; "
            "--level overrides)")


def main(argv: list[str] | None = None) -> int:
    from zubov_exp.models import load_model
    from zubov_exp.models.io import OUTSIDE_POLICIES

    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("model", type=Path, help="model folder (e.g. models/ne39)")
    ap.add_argument("input", type=Path, help="states, .npy or .csv, shape (N, dim)")
    ap.add_argument("--out", type=Path, default=None, help="CSV to write (default: stdout)")
    ap.add_argument("--level", type=float, default=None,
                    help="stable if V_NN < level (default: the attached certificate's level, "
                         "else 0.99)")
    ap.add_argument("--outside", choices=OUTSIDE_POLICIES, default="unstable",
                    help="verdict of a state outside the model's region: unstable (default), "
                         "raise (an error), extrapolate (V_NN < level as inside)")
    args = ap.parse_args(argv)
    try:
        model = load_model(args.model)
        x = read_states(args.input, state_names(model))
        level, why = model.verdict_level(args.level)
        V = model(x)
        in_region = model.in_region(x)
        inside = model.predict_doa(x, level=level, outside=args.outside)
    except (ValueError, OSError, csv.Error) as exc:
        print(f"{PROG}: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return USER_ERROR
    n_out = int((~in_region).sum())
    print(level_line(model, level, why), file=sys.stderr)
    then = ("their verdict extrapolates V_NN" if args.outside == "extrapolate" else
            "called unstable (inside_doa = 0)")
    print(f"{PROG}: {n_out} of {len(x)} rows outside the model's region (in_region = 0)"
          + (f": {then}" if n_out else ""), file=sys.stderr)
    rows = np.column_stack([V, inside.astype(int), in_region.astype(int)])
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
