"""The `small` profile: every stage of ``dvc.yaml`` at toy sizes (about 22 min on 2 cores).

    python experiments/small/run.py            # all stages, in dvc.yaml's order
    python experiments/small/run.py vdp ne39   # some of them

It runs dvc.yaml's stage commands as they are written (from the repository root, as ``dvc
repro`` does), with ``ZUBOV_EXP_PROFILE=small`` in their environment: each
command makes itself small (``src/zubov_exp/profile.py``). The Hydra app adds
``+profile=small`` (``conf/profile/small.yaml``: 400 samples, 150-200 trajectories, 4 epochs,
40 boundary pairs in 5 rounds) and thins the sweeps of the experiment configs; the
certificates take at most 400 fresh samples (the formal proof boxes no smaller than 0.02) and
attach nothing; the summaries and the scaling study read and write the profile's folders; the
studies of the shipped models (``zubov_exp.profile.NO_SMALL_FORM``) are skipped. Everything
lands in ``outputs/small/`` (figures in ``outputs/small/paper_figures``, the MLflow store
``outputs/small/mlflow.db`` with its artifacts in ``outputs/small/mlartifacts``):
``paper_figures/``, ``models/`` and ``dvc.lock`` are never touched, so the committed results
stay what ``dvc repro`` made. The numbers it prints are not results; it shows that the whole
pipeline runs (``make run``).

Ctrl-C (or SIGTERM) stops the stage that runs: the stage's command gets one SIGINT (it runs in
a process group of its own, so that the terminal's Ctrl-C does not reach it a second time),
ends as it ends on Ctrl-C (the app: its MLflow run KILLED, Algorithm 1's finished shards kept)
and is waited for; then one line names the stage and the exit code is 130.
"""

from __future__ import annotations

import argparse
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

from zubov_exp import profile

REPO = Path(__file__).resolve().parents[2]
PROFILE = "small"
FIGS = profile.figures_root(PROFILE)
#: exit code of an interrupted run (128 + SIGINT, like the app's)
INTERRUPTED = 130
#: a stage command's exit codes that mean it was interrupted, not that it failed
INTERRUPT_CODES = (INTERRUPTED, -signal.SIGINT, -signal.SIGTERM)


def small_command(cmd: str) -> list[str] | None:
    """What runs dvc.yaml's command ``cmd`` in the small profile: its words, unchanged (split
    as the shell splits them; the commands are simple ones, and ``zubov-exp clean`` globs
    itself), run from the repository root with the profile's variable set
    (:func:`run_command`); None: not run here (a study of a shipped model,
    ``zubov_exp.profile.NO_SMALL_FORM``, has no toy size)."""
    argv = shlex.split(cmd)
    return None if profile.skipped(argv) else argv


def run_command(argv: list[str]) -> int:
    """Run one stage command, with the profile's variable set, and return its exit code. It
    runs in a process group of its own:
    a Ctrl-C at the terminal raises KeyboardInterrupt here only, and is passed on to it as one
    SIGINT; we wait until it has ended the way it ends on Ctrl-C (a second Ctrl-C kills it),
    then re-raise."""
    env = {**os.environ, profile.ENV: PROFILE}
    proc = subprocess.Popen(argv, cwd=REPO, process_group=0, env=env)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait()
        except KeyboardInterrupt:  # a second Ctrl-C: stop it now
            proc.kill()
            proc.wait()
        raise


def interrupted_line(name: str, done: int, total: int) -> str:
    return (f"small profile: interrupted: stage {name} stopped ({done} of {total} stages done); "
            f"finished stages' outputs and data are kept, rerun resumes")


def _sigterm(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("stages", nargs="*", help="dvc.yaml stage names (default: all)")
    ap.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    args = ap.parse_args(argv)
    stages = yaml.safe_load((REPO / "dvc.yaml").read_text())["stages"]
    unknown = [s for s in args.stages if s not in stages]
    if unknown:
        raise SystemExit(f"unknown stage(s) {unknown}; dvc.yaml has {list(stages)}")
    names = args.stages or list(stages)
    if not args.dry_run:
        FIGS.mkdir(parents=True, exist_ok=True)
    t_all = time.perf_counter()
    n_commands = 0
    previous = signal.signal(signal.SIGTERM, _sigterm)  # SIGTERM stops a stage as Ctrl-C does
    # Ctrl-C raises KeyboardInterrupt here, whatever a library imported before set (dask_jobqueue
    # binds it to sys.exit)
    previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    name, i = names[0], 1
    try:
        for i, name in enumerate(names, 1):
            cmds = stages[name]["cmd"]
            t0 = time.perf_counter()
            for cmd in [cmds] if isinstance(cmds, str) else cmds:
                run = small_command(cmd)
                if run is None:
                    print(f"[{i}/{len(names)}] {name}: skipped in the small profile ({cmd})", flush=True)
                    continue
                print(f"[{i}/{len(names)}] {name}: {cmd}", flush=True)
                n_commands += 1
                if args.dry_run:  # the commands only: nothing ran, so no timings either
                    continue
                rc = run_command(run)
                if rc in INTERRUPT_CODES:  # interrupted by a signal of its own
                    raise KeyboardInterrupt(rc)
                if rc:
                    print(f"small profile: stage {name} failed (exit {rc})", file=sys.stderr)
                    return rc
            if not args.dry_run:
                print(f"[{i}/{len(names)}] {name} done in {time.perf_counter() - t0:.0f} s", flush=True)
    except KeyboardInterrupt:
        print(interrupted_line(name, i - 1, len(names)), file=sys.stderr)
        return INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)
    if args.dry_run:
        print(f"small profile, dry run: {n_commands} commands of {len(names)} stages, none run")
        return 0
    print(f"small profile: {len(names)} stages in {time.perf_counter() - t_all:.0f} s; "
          f"figures in {FIGS.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
