"""Algorithm 1 shards on Dask (zubov_exp.executors): same data as serial, resumable, and a
shard whose worker dies is recomputed elsewhere."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import cloudpickle
import numpy as np
import pytest

from zubov_exp import load_system, zubov_values
from zubov_exp.data import build_dataset, run_sharded
from zubov_exp.executors import DaskExecutor, ExecutorError, SerialExecutor, make_executor

# the functions of this module travel to the workers by value (tests/ is not importable there)
cloudpickle.register_pickle_by_value(sys.modules[__name__])

VDP = load_system("vdp")
DATA = dict(n_traj=40, seed=5, alpha=None, k=3, shard_size=10, M=200.0, record_n=41, record_t=20.0)


@pytest.fixture(scope="module")
def dask_executor():
    with DaskExecutor(n_workers=2, threads_per_worker=1) as ex:
        yield ex


def _same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        if key == "wall_time":
            continue
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_dataset_on_dask_is_bit_identical_to_serial(tmp_path, dask_executor):
    serial = build_dataset(VDP, VDP.region, folder=tmp_path / "serial", **DATA)
    dask = build_dataset(VDP, VDP.region, folder=tmp_path / "dask", executor=dask_executor, **DATA)
    assert len(serial["V"]) > DATA["n_traj"]  # trajectory points were added
    _same(serial, dask)
    assert sorted(p.name for p in (tmp_path / "dask").iterdir()) == \
        sorted(p.name for p in (tmp_path / "serial").iterdir())


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_zubov_values_on_dask_equals_serial(dask_executor):
    x = np.random.default_rng(0).uniform(-3, 3, size=(30, 2))
    a = zubov_values(VDP, x, M=200.0, batch_size=8)
    b = zubov_values(VDP, x, M=200.0, batch_size=8, executor=dask_executor)
    for key in ("V", "I", "z", "status", "n_steps", "t_final"):
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)
    assert (a.status == 0).any() and (a.V == 1).any()  # both kinds of sample present


def _square(rows, update, start):
    return {"y": rows ** 2, "start": np.full(len(rows), start)}


def _dies_once(marker_dir):
    """A shard computation that kills its own worker process the first time it runs shard 20."""
    def compute(rows, update, start):
        marker = Path(marker_dir) / f"ran_{start}_{os.getpid()}"
        if start == 20 and not any(Path(marker_dir).glob("killed_*")):
            (Path(marker_dir) / f"killed_{os.getpid()}").touch()
            os._exit(1)  # the worker dies with the shard in flight
        marker.touch()
        return _square(rows, update, start)
    return compute


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_killed_worker_shard_is_recomputed(tmp_path, dask_executor):
    x = np.arange(60, dtype=float).reshape(-1, 1)
    marks = tmp_path / "marks"
    marks.mkdir()
    out = run_sharded(x, _dies_once(marks), tmp_path / "shards", "k", shard_size=10,
                      executor=dask_executor)
    assert len(list(marks.glob("killed_*"))) == 1  # a worker did die
    assert list(marks.glob("ran_20_*"))  # and its shard ran again, elsewhere
    ref = run_sharded(x, _square, tmp_path / "ref", "k", shard_size=10)
    _same(out, ref)


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_interrupted_run_resumes_on_dask(tmp_path, dask_executor):
    x = np.arange(50, dtype=float).reshape(-1, 1)
    calls = []

    def stop_at_30(rows, update, start):
        if start == 30:
            raise KeyboardInterrupt
        calls.append(start)
        return _square(rows, update, start)

    with pytest.raises(KeyboardInterrupt):
        run_sharded(x, stop_at_30, tmp_path / "s", "k", shard_size=10)
    assert calls == [0, 10, 20]
    marks = tmp_path / "marks"
    marks.mkdir()

    def counted(rows, update, start):
        (marks / str(start)).touch()
        return _square(rows, update, start)

    out = run_sharded(x, counted, tmp_path / "s", "k", shard_size=10, executor=dask_executor)
    assert sorted(int(p.name) for p in marks.iterdir()) == [30, 40]  # only the missing shards
    _same(out, run_sharded(x, _square, tmp_path / "ref", "k", shard_size=10))


def test_make_executor_names_and_errors():
    assert isinstance(make_executor(None)[0], SerialExecutor)
    assert isinstance(make_executor("serial")[0], SerialExecutor)
    ex, owned = make_executor({"name": "dask", "n_workers": 3})
    assert isinstance(ex, DaskExecutor) and owned and ex.n_workers == 3
    with pytest.raises(ExecutorError, match="unknown executor 'ray'; expected 'serial' or 'dask'"):
        make_executor("ray")
    with pytest.raises(ExecutorError, match="n_workers must be a positive integer, got 0"):
        DaskExecutor(n_workers=0)
    with pytest.raises(ExecutorError, match=r"threads_per_worker must be a positive integer, got -2"):
        DaskExecutor(threads_per_worker=-2)
    with pytest.raises(ExecutorError, match=r"unknown executor option\(s\) \['workers'\]"):
        make_executor({"name": "dask", "workers": 2})
    with pytest.raises(ExecutorError, match="unknown executor"):
        zubov_values(VDP, [0.1, 0.1], M=10.0, executor="ray")


def test_unreachable_scheduler_is_named():
    ex = DaskExecutor(address="tcp://127.0.0.1:9", connect_timeout=2.0)
    with pytest.raises(ExecutorError, match=r"cannot reach the Dask scheduler at executor.address='tcp://127.0.0.1:9'"):
        zubov_values(VDP, [[0.1, 0.1]], M=10.0, executor=ex)


@pytest.mark.slow  # > 15 s on the 2 cores: make test-slow
def test_config_executor_errors(app_cfg):
    """The app's checks (the CLI prints them as one line, exit 2: test_cli.py)."""
    from hydra.errors import MissingConfigException

    from zubov_exp.app.main import run
    from zubov_exp.config import validate
    from zubov_exp.errors import ConfigError

    with pytest.raises(ConfigError, match="executor.n_workers must be a positive integer, got 0"):
        validate(app_cfg("executor=dask", "executor.n_workers=0"))
    with pytest.raises(MissingConfigException, match="ray"):
        app_cfg("executor=ray")
    cfg = app_cfg("executor=dask", "executor.address=tcp://127.0.0.1:9", "stages=[ivalues]",
                  "tracking.enabled=false", "sampler.n=4")
    with pytest.raises(ExecutorError, match=r"cannot reach the Dask scheduler at executor.address='tcp://127.0.0.1:9'"):
        run(cfg)


def test_slurm_config_builds_a_jobqueue_cluster(app_cfg, tmp_path):
    """conf/executor/slurm.yaml: the SLURM job each worker would be (nothing is submitted)."""
    from zubov_exp.config import validate

    cfg = validate(app_cfg("executor=slurm", "executor.cluster.queue=short", "executor.jobs=20"))
    ex, _ = make_executor(cfg.executor)
    assert isinstance(ex, DaskExecutor) and ex.jobs == 20
    cluster = ex.build_cluster()
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert type(cluster).__name__ == "SLURMCluster"
    for line in ("#SBATCH -p short", "#SBATCH --cpus-per-task=1", "#SBATCH -t 02:00:00", "--nthreads 1"):
        assert line in script, script


def test_keep_sigint_undoes_a_librarys_ctrl_c_binding():
    """Instantiating a dask_jobqueue cluster imports its runner, which binds SIGINT to
    sys.exit(): build_cluster restores the handler, so Ctrl-C stays a KeyboardInterrupt."""
    import signal

    from zubov_exp.executors import keep_sigint

    before = signal.getsignal(signal.SIGINT)
    with keep_sigint():
        signal.signal(signal.SIGINT, lambda *_: None)
    assert signal.getsignal(signal.SIGINT) is before
