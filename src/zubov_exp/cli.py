"""``zubov-exp``: one command line with a subcommand per job.

    zubov-exp --help                      the subcommands
    zubov-exp run +experiment=vdp         the Hydra app (= python -m zubov_exp)
    zubov-exp predict models/vdp x.csv    V_NN and the verdict of states in a CSV file
    zubov-exp certify --model models/vdp --system vdp --kind statistical --out c.json
    zubov-exp cct --out cct.json          critical clearing times of the NE39 cases
    zubov-exp study threshold             one of the NE39 studies (study --help lists them)
    zubov-exp results                     paper_figures/RESULTS.md from the metrics JSON
    zubov-exp import-runs                 the committed results into an MLflow store
    zubov-exp clean 'paper_figures/abl_alpha_*.png'   files of paper_figures/ (a sweep's members)

Each subcommand is the module named in :data:`SUBCOMMANDS` (``python -m MODULE`` still works)
and takes the same arguments. Whatever runs, Ctrl-C and SIGTERM end it with one line and exit
code 130, a usage error with one line and exit code 2. With ``ZUBOV_EXP_PROFILE=small`` each
subcommand runs its small form and writes under ``outputs/small/`` (:mod:`zubov_exp.profile`).
"""

from __future__ import annotations

import importlib
import sys
from typing import Callable, NoReturn, Sequence

from zubov_exp.interrupts import INTERRUPTED, sigterm_as_interrupt
from zubov_exp.profile import NO_SMALL_FORM, is_small

PROG = "zubov-exp"
USER_ERROR = 2

#: subcommand: (module, the function that takes argv, one line of help)
SUBCOMMANDS: dict[str, tuple[str, str, str]] = {
    "run": ("zubov_exp.__main__", "main", "the Hydra app: stages of an experiment (+experiment=NAME)"),
    "predict": ("zubov_exp.predict", "main", "V_NN and the verdict of the states in a CSV file"),
    "certify": ("zubov_exp.certify.__main__", "main", "a statistical or formal certificate of a model"),
    "cct": ("zubov_exp.transient.study", "main", "the critical clearing time study (NE39 faults)"),
    "study": ("", "", "one of the studies: zubov-exp study NAME [ARGS]"),
    "results": ("zubov_exp.studies.results", "main", "paper_figures/RESULTS.md from the metrics JSON"),
    "import-runs": ("zubov_exp.tracking_import", "main", "load paper_figures/metrics into an MLflow store"),
    "clean": ("zubov_exp.profile", "clean", "remove a sweep's member figures: clean 'paper_figures/PATTERN'"),
}
#: ``zubov-exp study NAME``: the function of ``zubov_exp.studies.NAME`` that takes argv
STUDIES: dict[str, str] = {
    "threshold": "main", "label_check": "main", "short_horizon": "main",
    "energy_feature": "main", "classifier_scaling": "main", "summarize_ablations": "cli",
    "summarize_damping": "main", "headline": "main",
}


def usage() -> str:
    width = max(map(len, SUBCOMMANDS))
    lines = [f"usage: {PROG} SUBCOMMAND [ARGS ...]   ({PROG} SUBCOMMAND --help for its own)", "",
             "subcommands:"]
    lines += [f"  {name:<{width}}  {text}" for name, (_, _, text) in SUBCOMMANDS.items()]
    lines += ["", f"studies ({PROG} study NAME): {', '.join(STUDIES)}"]
    return "\n".join(lines)


def fail(message: str) -> NoReturn:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    sys.exit(USER_ERROR)


def resolve(argv: Sequence[str]) -> tuple[str, Callable, list[str]]:
    """(the name shown in messages, the function to call, its arguments) for ``argv``."""
    if not argv or argv[0] in ("-h", "--help"):
        print(usage())
        sys.exit(0 if argv else USER_ERROR)
    name, rest = argv[0], list(argv[1:])
    if name not in SUBCOMMANDS:
        fail(f"unknown subcommand {name!r}; expected one of [{', '.join(SUBCOMMANDS)}]")
    if name == "study":
        if not rest or rest[0] in ("-h", "--help"):
            print(f"usage: {PROG} study NAME [ARGS ...]; NAME one of [{', '.join(STUDIES)}]")
            sys.exit(0 if rest else USER_ERROR)
        study, rest = rest[0], rest[1:]
        if study not in STUDIES:
            fail(f"unknown study {study!r}; expected one of [{', '.join(STUDIES)}]")
        module, func = f"zubov_exp.studies.{study}", STUDIES[study]
        name = f"study {study}"
    else:
        module, func, _ = SUBCOMMANDS[name]
    if module in NO_SMALL_FORM and is_small():  # a study of a shipped model: no toy size
        return name, lambda _argv: print(f"{PROG} {name}: skipped in the small profile "
                                         f"(no toy size)", file=sys.stderr), rest
    fn = getattr(importlib.import_module(module), func)
    if name == "run":  # the Hydra app reads sys.argv itself
        sys.argv = [sys.argv[0], *rest]
        return name, lambda _argv: fn(), rest
    return name, fn, rest


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    name, fn, rest = resolve(argv)
    try:
        with sigterm_as_interrupt():
            out = fn(rest)
    except KeyboardInterrupt:
        print(f"{PROG} {name}: interrupted; what it had finished is kept", file=sys.stderr)
        return INTERRUPTED
    return out if isinstance(out, int) and not isinstance(out, bool) else 0


if __name__ == "__main__":
    sys.exit(main())
