"""The `small` profile: every stage of ``dvc.yaml`` at toy sizes (about 22 min on 2 cores).

    python experiments/small/run.py            # all stages, in dvc.yaml's order
    python experiments/small/run.py vdp ne39   # some of them

It reads the stage commands from ``dvc.yaml`` (so it cannot drift from the pipeline) and runs
each with ``+profile=small`` (``conf/profile/small.yaml``: 400 samples, 150-200 trajectories,
4 epochs, 40 boundary pairs in 5 rounds) added after ``+experiment=...`` and nothing else: the profile
alone makes each experiment small. Sweeps keep their first, middle and last values (the size
grid its corners), and the data-size sweep's values, given on the command line, are scaled
down 10x. Everything lands in ``outputs/small/`` (figures in ``outputs/small/paper_figures``,
the MLflow store ``outputs/small/mlflow.db`` with its artifacts in
``outputs/small/mlartifacts``): ``paper_figures/``, ``models/`` and ``dvc.lock`` are never
touched, so the committed results stay what ``dvc repro`` made. The numbers it prints are not
results; it shows that the whole pipeline runs (``make run``).

Ctrl-C (or SIGTERM) stops the stage that runs: the stage's command gets one SIGINT (it runs in
a process group of its own, so that the terminal's Ctrl-C does not reach it a second time),
ends as it ends on Ctrl-C (the app: its MLflow run KILLED, Algorithm 1's finished shards kept)
and is waited for; then one line names the stage and the exit code is 130.
"""

from __future__ import annotations

import argparse
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
OUT = REPO / "outputs" / "small"
FIGS = OUT / "paper_figures"
PROFILE = "+profile=small"
#: sweep keys whose values are scaled down, not just thinned
SCALE = {"data.n_traj_train": 0.1}
#: exit code of an interrupted run (128 + SIGINT, like the app's)
INTERRUPTED = 130
#: a stage command's exit codes that mean it was interrupted, not that it failed
INTERRUPT_CODES = (INTERRUPTED, -signal.SIGINT, -signal.SIGTERM)


def thin(values: list[str], keep: int) -> list[str]:
    """First, middle and last (``keep`` = 3) or first and last (``keep`` = 2) of a sweep."""
    if len(values) <= keep:
        return values
    idx = [0, len(values) // 2, len(values) - 1] if keep == 3 else [0, len(values) - 1]
    return [values[i] for i in idx]


def small_app_command(argv: list[str]) -> list[str]:
    """A ``python -m zubov_exp ...`` command with the small profile and thinned sweeps."""
    sweeps = [a for a in argv if "," in a.partition("=")[2] and not a.partition("=")[2].startswith("[")]
    keep = 2 if len(sweeps) > 1 else 3
    out = []
    experiment = None
    for a in argv:
        key, _, val = a.partition("=")
        if a in sweeps:
            vals = thin(val.split(","), keep)
            if key in SCALE:
                vals = [str(max(1, round(int(v) * SCALE[key]))) for v in vals]
            a = f"{key}={','.join(vals)}"
        out.append(a)
        if key == "+experiment":
            experiment = val
            out.append(PROFILE)
    if experiment is None:
        raise SystemExit(f"no +experiment= in {shlex.join(argv)}")
    return out


#: the summaries, pointed at the small profile's metrics and figures
SUMMARIES = {"zubov_exp.studies.summarize_ablations": ["--metrics", str(FIGS / "metrics"), "--figures", str(FIGS)],
             "zubov_exp.studies.summarize_damping": ["--figures", str(FIGS)],
             # the scaling study at toy size: three small grids, tiny budgets, its model kept
             # in outputs/small/scaling/shipped (models/wecc is left as dvc repro made it)
             "zubov_exp.studies.scaling": ["--small", "--figures", str(FIGS), "--outputs", str(OUT)]}
#: commands of the shipped models that take sizes as options: the small value of each option
#: (the certificates, on the committed model: 400 fresh Algorithm 1 samples instead of 20,000;
#: the formal proof with boxes no smaller than 0.02, about a minute instead of nine)
SHRINK = {"zubov_exp.certify": {"--n": "400"}}
#: options of a stage command that write into models/ (left out in the small profile)
PUBLISHING = {"--attach"}
#: options added to a command that has ``--kind VALUE`` (the formal proof's coarse boxes)
ADD = {("zubov_exp.certify", "formal"): ["--min-width", "0.02"]}


def shrink_options(module: str, argv: list[str]) -> list[str]:
    """``argv`` with the sizes of SHRINK[module] made small, every path under
    ``paper_figures/`` moved to ``outputs/small/paper_figures/`` and the options that write
    beside a shipped model (``--attach``: ``models/<name>.certificate.json``) dropped: the
    small profile never publishes."""
    sizes = SHRINK[module]
    out = [a for a in argv if a not in PUBLISHING]
    for i, a in enumerate(out[:-1]):
        if a in sizes:
            out[i + 1] = sizes[a]
        elif out[i + 1].startswith("paper_figures/"):
            out[i + 1] = str(FIGS / out[i + 1].removeprefix("paper_figures/"))
    kind = out[out.index("--kind") + 1] if "--kind" in out[:-1] else None
    return out + ADD.get((module, kind), [])


def small_command(cmd: str) -> list[str] | None:
    """Rewrite one stage command of dvc.yaml for the small profile; None: not run here (the
    studies of the shipped model, ``python -m zubov_exp.studies.*``, have no toy size)."""
    argv = shlex.split(cmd)
    if argv[0].endswith("python"):
        argv[0] = sys.executable
        if argv[1:3] == ["-m", "zubov_exp"]:
            return argv[:3] + small_app_command(argv[3:])
        module = argv[2] if argv[1] == "-m" else None
        if module in SUMMARIES:
            return argv + SUMMARIES[module]
        if module in SHRINK:
            return shrink_options(module, argv)
        if module and module.startswith("zubov_exp.studies."):
            return None
        raise SystemExit(f"small profile: do not know how to shrink {cmd!r}")
    if argv[:2] == ["rm", "-f"]:  # the sweeps' member figures: globbed here, no shell
        return ["rm", "-f"] + sorted(str(p) for pat in argv[2:] for p in OUT.glob(pat))
    raise SystemExit(f"small profile: unknown command {cmd!r}")


def run_command(argv: list[str]) -> int:
    """Run one stage command and return its exit code. It runs in a process group of its own:
    a Ctrl-C at the terminal raises KeyboardInterrupt here only, and is passed on to it as one
    SIGINT; we wait until it has ended the way it ends on Ctrl-C (a second Ctrl-C kills it),
    then re-raise."""
    proc = subprocess.Popen(argv, cwd=REPO, process_group=0)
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
                print(f"[{i}/{len(names)}] {name}: {shlex.join(run)}", flush=True)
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
