"""Ctrl-C / SIGTERM behave one way everywhere (issue 23, item 4): one line naming the stage
that stopped, exit code 130, the MLflow run KILLED, the finished data kept. During training
too (Lightning would print its own message, ignore SIGINT and exit 1), and in
``experiments/small/run.py`` (``make run``)."""

from __future__ import annotations

import json
import logging
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from zubov_exp.interrupts import StageInterrupted, interrupt_message
from zubov_exp.models import NetworkConfig, TrainerConfig, train_model
from zubov_exp.models.train import HistoryCallback
from zubov_exp.paths import REPO_ROOT

LIGHTNING_SAYS = "Detected KeyboardInterrupt"


def _runs(uri):
    """Every run of the store, whatever MLflow experiment it was filed under."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(uri)
    return client.search_runs([e.experiment_id for e in client.search_experiments()])


# --- the app, a real process --------------------------------------------------------------------

@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_interrupt_during_training_exits_130_and_ends_the_run_killed(tmp_path, sig):
    """``+experiment=vdp_nn`` at toy sizes with epochs without end: the signal is sent once the
    first epoch's checkpoint exists, so Lightning's ``fit`` is running when it arrives."""
    out = tmp_path / "out"
    args = [sys.executable, "-m", "zubov_exp", "+experiment=vdp_nn", "stages=[generate,train,evaluate]",
            "data.n_traj=40", "data.n_traj_train=40", "data.boundary_pairs=0", "data.calib=false",
            "model.kind=regressor", "trainer=tiny", "trainer.max_epochs=1000000", "trainer.lbfgs_steps=0",
            "evaluate.export=null", f"paths.outputs={out}", f"paths.figures={tmp_path}/fig"]
    # progress on (the default): Lightning's own messages would show
    env = {k: v for k, v in os.environ.items() if k not in ("HYDRA_FULL_ERROR", "ZUBOV_DEBUG")}
    p = subprocess.Popen(args, cwd=REPO_ROOT, env={**env, "OMP_NUM_THREADS": "1"},
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 45
        while not list(out.rglob("checkpoints/best.ckpt")):
            assert p.poll() is None, p.communicate()[1][-3000:]
            assert time.monotonic() < deadline, "training did not start in 45 s"
            time.sleep(0.1)
        time.sleep(0.5)  # a few epochs in
        p.send_signal(sig)
        stdout, stderr = p.communicate(timeout=40)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 130, stderr[-3000:]
    said = [ln for ln in (stdout + stderr).splitlines() if "interrupted" in ln]
    assert said == ["zubov_exp: interrupted: stage train stopped (after generate); finished data "
                    "and Algorithm 1's finished shards are kept, the same command resumes"], said
    assert LIGHTNING_SAYS not in stdout + stderr and "Traceback" not in stderr
    (run,) = _runs(f"sqlite:///{out}/mlflow.db")
    assert run.info.status == "KILLED"
    # nothing finished is lost: the generated sets are where a rerun finds them
    assert {f.name.split("-")[1] for f in (out / "datasets").glob("vdp-*.npz")} == {"train", "val"}


# --- the app's pieces, in this process ------------------------------------------------------------

def test_a_stage_interrupt_names_the_stage_and_ends_the_run_killed(app_cfg, tmp_path, monkeypatch):
    from zubov_exp.app import registry
    from zubov_exp.app.main import run

    def stopped(ctx):
        raise KeyboardInterrupt

    monkeypatch.setitem(registry.STAGE_FUNCTIONS, "levelcurves", stopped)
    with pytest.raises(StageInterrupted) as info:
        run(app_cfg("stages=[tanh,levelcurves]"), ["+experiment=vdp", "stages=[tanh,levelcurves]"])
    assert (info.value.stage, info.value.done) == ("levelcurves", ["tanh"])
    assert isinstance(info.value, KeyboardInterrupt)
    (r,) = _runs(f"sqlite:///{tmp_path}/mlflow.db")
    assert r.info.status == "KILLED"
    assert interrupt_message(info.value).startswith("interrupted: stage levelcurves stopped (after tanh); ")
    assert interrupt_message(KeyboardInterrupt()).startswith("interrupted; finished data")


def _data(n, seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-1, 1, (n, 2))
    return {"x": x, "V": np.tanh((x * x).sum(1)), "kind": np.zeros(n, np.int8)}


def _train(tmp_path):
    net = NetworkConfig(name="small", depth=1, width=4)
    tr = TrainerConfig(name="t", batch_size=64, max_epochs=1000, lbfgs_steps=0, num_threads=1,
                       early_stopping_patience=None)
    return train_model(_data(200, 0), _data(50, 1), network=net, trainer=tr, region_low=[-1, -1],
                       region_high=[1, 1], out_dir=tmp_path, progress=True)


def _at_epoch(n, action, monkeypatch):
    """Run ``action()`` at the end of training epoch ``n``, inside Lightning's ``fit``."""
    original = HistoryCallback.on_train_epoch_end

    def hook(self, trainer, module):
        original(self, trainer, module)
        if trainer.current_epoch + 1 == n:
            action()

    monkeypatch.setattr(HistoryCallback, "on_train_epoch_end", hook)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_during_fit_leaves_train_model_as_keyboard_interrupt(tmp_path, monkeypatch, caplog, sig):
    def as_interrupt(signum, frame):  # what the app does with SIGTERM (interrupts.sigterm_as_interrupt)
        raise KeyboardInterrupt(signum)

    before_term = signal.signal(signal.SIGTERM, as_interrupt)
    before_int = signal.getsignal(signal.SIGINT)
    _at_epoch(3, lambda: signal.raise_signal(sig), monkeypatch)
    try:
        with caplog.at_level(logging.INFO), pytest.raises(KeyboardInterrupt):
            _train(tmp_path)  # Lightning alone: SystemExit(1)
        assert signal.getsignal(signal.SIGINT) is before_int  # not Lightning's SIG_IGN
        assert signal.getsignal(signal.SIGTERM) is as_interrupt
    finally:
        signal.signal(signal.SIGTERM, before_term)
    assert LIGHTNING_SAYS not in caplog.text


def test_a_signal_whose_exception_was_dropped_still_stops_fit(tmp_path, monkeypatch, caplog):
    """The handler's exception lands in a finalizer (here a ``try/except`` standing for one)
    and is dropped: the signal is raised again at the next batch, not trained through (one
    CI run did: exit 0 after a SIGINT). Six epochs; without the pending signal fit would
    finish them and return."""
    def dropped():
        try:
            signal.raise_signal(signal.SIGINT)
        except BaseException:  # what "Exception ignored in __del__" does to it
            pass

    _at_epoch(2, dropped, monkeypatch)
    epochs = []
    original = HistoryCallback.on_train_batch_start

    def count(self, trainer, *args):
        epochs.append(trainer.current_epoch)
        return original(self, trainer, *args)

    monkeypatch.setattr(HistoryCallback, "on_train_batch_start", count, raising=False)
    net = NetworkConfig(name="small", depth=1, width=4)
    tr = TrainerConfig(name="t", batch_size=64, max_epochs=6, lbfgs_steps=0, num_threads=1,
                       early_stopping_patience=None)
    before = signal.getsignal(signal.SIGINT)
    with caplog.at_level(logging.INFO), pytest.raises(KeyboardInterrupt, match="signal 2"):
        train_model(_data(200, 0), _data(50, 1), network=net, trainer=tr, region_low=[-1, -1],
                    region_high=[1, 1], out_dir=tmp_path, progress=False)
    assert max(epochs) <= 2, sorted(set(epochs))  # stopped in epoch 3 (index 2) at the latest
    assert signal.getsignal(signal.SIGINT) is before
    assert LIGHTNING_SAYS not in caplog.text


def test_a_keyboard_interrupt_that_reaches_lightning_still_leaves_as_one(tmp_path, monkeypatch, caplog):
    """Raised inside fit without a signal (our handler is not involved): Lightning catches it,
    sets SIGINT to "ignore" and exits 1; train_model turns that back and restores SIGINT."""
    def stop():
        raise KeyboardInterrupt("raised, not signalled")

    before = signal.getsignal(signal.SIGINT)
    _at_epoch(2, stop, monkeypatch)
    with caplog.at_level(logging.INFO), pytest.raises(KeyboardInterrupt, match="raised, not signalled"):
        _train(tmp_path)
    assert signal.getsignal(signal.SIGINT) is before
    assert LIGHTNING_SAYS not in caplog.text


# --- experiments/small/run.py (make run) ----------------------------------------------------------

def _stub(tmp_path, body: str) -> list[str]:
    """A stage command: a Python script that writes ``started`` and then does ``body``."""
    script = tmp_path / "stage.py"
    script.write_text(textwrap.dedent(f"""
        import os, pathlib, signal, sys, time
        here = pathlib.Path({str(tmp_path)!r})
        (here / "started").write_text(str(os.getpid()))
    """) + textwrap.dedent(body))
    return [sys.executable, str(script)]


INTERRUPTIBLE = """
    try:
        time.sleep(60)
    except KeyboardInterrupt:
        with open(here / "sigints", "a") as f:
            f.write("1")
        time.sleep(0.5)  # its own clean-up, which the runner waits for
        (here / "cleaned").write_text("yes")
        sys.exit(130)
"""


def _interrupt_runner_when_started(tmp_path, sig=signal.SIGINT):
    def fire():
        deadline = time.monotonic() + 30
        while not (tmp_path / "started").exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(0.3)
        os.kill(os.getpid(), sig)  # to this process (the runner) only, as the terminal's Ctrl-C does

    import threading

    threading.Thread(target=fire, daemon=True).start()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_small_runner_interrupt_stops_the_stage_once_and_says_so(small, tmp_path, monkeypatch, capsys, sig):
    stub = _stub(tmp_path, INTERRUPTIBLE)
    monkeypatch.setattr(small, "small_command", lambda cmd: stub)
    term_before = signal.getsignal(signal.SIGTERM)
    _interrupt_runner_when_started(tmp_path, sig)
    rc = small.main(["vdp", "vdp_nn"])
    err = capsys.readouterr().err
    assert rc == 130
    assert err.strip().splitlines() == [
        "small profile: interrupted: stage vdp stopped (0 of 2 stages done); finished stages' "
        "outputs and data are kept, rerun resumes"]
    # the stage got exactly one SIGINT and finished its clean-up before the runner returned
    assert (tmp_path / "sigints").read_text() == "1"
    assert (tmp_path / "cleaned").read_text() == "yes"
    assert signal.getsignal(signal.SIGTERM) is term_before  # the runner's SIGTERM handler is gone


def test_small_runner_treats_a_stage_that_exits_130_as_interrupted(small, tmp_path, monkeypatch, capsys):
    stub = _stub(tmp_path, "sys.exit(130)\n")
    monkeypatch.setattr(small, "small_command", lambda cmd: stub)
    rc = small.main(["vdp", "vdp_nn"])
    out, err = capsys.readouterr()
    assert rc == 130 and "failed" not in err
    assert err.strip().splitlines() == [small.interrupted_line("vdp", 0, 2)]
    assert "vdp_nn" not in out  # the next stage did not start


def test_small_runner_still_reports_a_failed_stage(small, tmp_path, monkeypatch, capsys):
    stub = _stub(tmp_path, "sys.exit(3)\n")
    monkeypatch.setattr(small, "small_command", lambda cmd: stub)
    assert small.main(["vdp"]) == 3
    assert capsys.readouterr().err.strip() == "small profile: stage vdp failed (exit 3)"


def test_small_runner_interrupt_after_a_library_rebound_ctrl_c(small, tmp_path, monkeypatch, capsys):
    """dask_jobqueue binds SIGINT to sys.exit() when imported (its runner module): the runner
    still turns Ctrl-C into its one line and exit 130, and gives the old handler back."""
    stub = _stub(tmp_path, INTERRUPTIBLE)
    monkeypatch.setattr(small, "small_command", lambda cmd: stub)
    before = signal.signal(signal.SIGINT, lambda *_: sys.exit())  # what that import does
    try:
        _interrupt_runner_when_started(tmp_path, signal.SIGINT)
        assert small.main(["vdp"]) == 130
        assert "interrupted: stage vdp stopped" in capsys.readouterr().err
        assert (tmp_path / "cleaned").read_text() == "yes"
        assert signal.getsignal(signal.SIGINT) is not signal.default_int_handler  # restored
    finally:
        signal.signal(signal.SIGINT, before)


def test_an_interrupted_fit_resumes_at_its_last_epoch(tmp_path, monkeypatch):
    """Interrupted in epoch 3 of 6 (before its end), the same call continues at epoch 3: the
    history keeps the two finished epochs as they were, four more run (not six), and the
    resume files are gone at the end; another config starts afresh."""
    net = NetworkConfig(name="small", depth=1, width=4)
    tr = TrainerConfig(name="t", batch_size=64, max_epochs=6, lbfgs_steps=0, num_threads=1,
                       early_stopping_patience=None)

    def train(trainer):
        return train_model(_data(200, 0), _data(50, 1), network=net, trainer=trainer,
                           region_low=[-1, -1], region_high=[1, 1], out_dir=tmp_path)

    def stop():
        raise KeyboardInterrupt("stop")

    ran = []
    original = HistoryCallback.on_train_epoch_end

    def hook(self, trainer, module):
        original(self, trainer, module)
        ran.append(trainer.current_epoch + 1)
        if ran == [1, 2, 3]:
            stop()

    monkeypatch.setattr(HistoryCallback, "on_train_epoch_end", hook)
    with pytest.raises(KeyboardInterrupt):
        train(tr)
    ckpts = tmp_path / "checkpoints"
    assert (ckpts / "last.ckpt").is_file() and (ckpts / "last.key").is_file()
    first = json.loads(json.dumps(_last_history(tmp_path)))
    assert first["epoch"] == [1, 2]
    _, hist = train(tr)
    assert ran == [1, 2, 3, 3, 4, 5, 6]  # epoch 3 again, then on: four more, not six
    assert hist["epoch"] == [1, 2, 3, 4, 5, 6]
    assert hist["train_loss"][:2] == first["train_loss"]
    assert not (ckpts / "last.ckpt").exists() and not (ckpts / "last.key").exists()

    ran.clear()
    with pytest.raises(KeyboardInterrupt):
        train(tr)  # interrupted again after 3
    _, hist = train(TrainerConfig(**{**tr.__dict__, "lr": tr.lr / 2}))  # another config
    assert ran == [1, 2, 3, 1, 2, 3, 4, 5, 6] and hist["epoch"] == [1, 2, 3, 4, 5, 6]
    assert not (ckpts / "last.ckpt").exists()


def _last_history(folder):
    """The history stored in ``checkpoints/last.ckpt`` (HistoryCallback's state)."""
    import torch

    state = torch.load(folder / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)
    (cb,) = [v for k, v in state["callbacks"].items() if "HistoryCallback" in k]
    return cb["history"]
