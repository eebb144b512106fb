"""Where Algorithm 1's shards run: in this process (``serial``) or as Dask tasks (``dask``).

Algorithm 1 treats every initial state on its own, so a data set is cut into shards
(:func:`zubov_exp.data.shards.run_sharded`) and the shards can run anywhere. An executor maps
a function over the shards and yields ``(index, result)`` as each one finishes; the caller
writes each finished shard to disk at once, so an interrupted run keeps its finished shards
whichever executor ran them.

``dask`` runs the shards on a ``distributed`` cluster: a ``LocalCluster`` started for the run
(``n_workers`` processes, ``threads_per_worker`` torch threads each), an existing scheduler
(``address``), or any cluster object that Hydra can instantiate (``cluster``: for example
``dask_jobqueue.SLURMCluster``, scaled to ``jobs`` jobs). Scheduling, retries and the
recomputation of a task whose worker died are Dask's; this module only adapts its futures
to the shard loop. A shard's result depends only on its rows and the configuration, so the
data set is bit-identical whichever executor ran it.
"""

from __future__ import annotations

import contextlib
import logging
import signal
import uuid
from typing import Any, Callable, Iterator, Sequence

from zubov_exp.checks import choices_text

log = logging.getLogger(__name__)

#: the executors a config (``executor.name``) or ``zubov_values(executor=...)`` may name
EXECUTORS = ("serial", "dask")


class ExecutorError(ValueError):
    """A bad executor setting or an unreachable scheduler (a user error: one line)."""


class Executor:
    """Maps a function over items, yielding ``(index, result)`` in the order they finish."""

    name = "executor"
    #: how many items it runs at once (a hint for cutting work into shards)
    parallelism = 1

    def map_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[tuple[int, Any]]:
        raise NotImplementedError

    def close(self) -> None:
        """Release what the executor started (a no-op for ``serial``)."""

    def __enter__(self) -> "Executor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class SerialExecutor(Executor):
    """One item after another, in this process and its torch threads."""

    name = "serial"

    def map_unordered(self, fn, items):
        for i, item in enumerate(items):
            yield i, fn(item)


def _positive_int(key: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ExecutorError(f"executor.{key} must be a positive integer, got {value!r}")
    return value


def _run_with_threads(fn: Callable, item: Any, threads: int | None) -> Any:
    """Run on a worker: torch uses the worker's share of the cores, not all of them."""
    if threads is not None:
        import torch

        if torch.get_num_threads() != threads:
            torch.set_num_threads(threads)
    return fn(item)


@contextlib.contextmanager
def keep_sigint() -> Iterator[None]:
    """Restore the SIGINT handler after the block. ``dask_jobqueue.runner`` sets one that calls
    ``sys.exit()`` on import, which would turn Ctrl-C into exit code 0 instead of a
    KeyboardInterrupt (one line, exit 130, the MLflow run KILLED)."""
    before = signal.getsignal(signal.SIGINT)
    try:
        yield
    finally:
        with contextlib.suppress(ValueError, TypeError):  # not the main thread / not settable
            signal.signal(signal.SIGINT, before)


class DaskExecutor(Executor):
    """Items as Dask tasks on a ``distributed`` cluster (started lazily, on first use).

    Exactly one of: ``address`` (a running scheduler, ``tcp://host:8786``), ``cluster`` (a
    cluster object, or a config with ``_target_`` for :func:`hydra.utils.instantiate`), or
    neither (a ``LocalCluster`` of ``n_workers`` processes with ``threads_per_worker`` threads).
    A cluster or client this executor started is closed by :meth:`close`.
    """

    name = "dask"

    def __init__(self, address: str | None = None, n_workers: int = 2, threads_per_worker: int = 1,
                 cluster: Any = None, jobs: int = 1, connect_timeout: float = 10.0):
        if address is not None and cluster is not None:
            raise ExecutorError("executor: give address (a running scheduler) or cluster, not both")
        if address is not None and (not isinstance(address, str) or not address.strip()):
            raise ExecutorError(f"executor.address must be a scheduler address like "
                                f"'tcp://host:8786', got {address!r}")
        self.address = address
        self.n_workers = _positive_int("n_workers", n_workers)
        self.threads_per_worker = _positive_int("threads_per_worker", threads_per_worker)
        self.jobs = _positive_int("jobs", jobs)
        self.cluster_spec = cluster
        self.connect_timeout = connect_timeout
        self._client = None
        self._cluster = None

    @property
    def parallelism(self) -> int:
        if self._client is not None:
            n = len(self._client.scheduler_info().get("workers", {}))
            if n:
                return n
        return self.n_workers if self.address is None and self.cluster_spec is None else self.jobs

    @property
    def client(self):
        """The ``distributed.Client`` (connects or starts the cluster on first use)."""
        if self._client is None:
            self._start()
        return self._client

    def _start(self) -> None:
        from distributed import Client

        if self.address is not None:
            try:
                self._client = Client(self.address, timeout=self.connect_timeout)
            except (OSError, TimeoutError) as exc:
                raise ExecutorError(f"cannot reach the Dask scheduler at executor.address="
                                    f"{self.address!r} within {self.connect_timeout:g} s "
                                    f"({type(exc).__name__})") from exc
            return
        self._cluster = self.build_cluster()
        if self.cluster_spec is not None:
            # a job-queue cluster counts jobs (each a worker here), any other cluster workers
            if type(self._cluster).__module__.startswith("dask_jobqueue"):
                self._cluster.scale(jobs=self.jobs)
            else:
                self._cluster.scale(self.jobs)
        self._client = Client(self._cluster)
        log.info("Dask cluster: %s", self._client)

    def build_cluster(self):
        """The cluster this executor runs on, not yet scaled: ``cluster`` instantiated, or a
        ``LocalCluster`` (worker processes, not threads: the integrator holds the GIL often)."""
        if self.cluster_spec is not None:
            cluster = self.cluster_spec
            if hasattr(cluster, "keys"):
                from hydra.utils import instantiate

                with keep_sigint():  # importing dask_jobqueue rebinds Ctrl-C
                    cluster = instantiate(cluster)
            return cluster
        from distributed import LocalCluster

        return LocalCluster(n_workers=self.n_workers, threads_per_worker=self.threads_per_worker,
                            processes=True, dashboard_address=None, silence_logs=logging.ERROR)

    def map_unordered(self, fn, items):
        from distributed import as_completed

        client = self.client
        threads = self.threads_per_worker if self.cluster_spec is None and self.address is None else None
        token = uuid.uuid4().hex[:8]
        futures = {client.submit(_run_with_threads, fn, item, threads, key=f"zubov-shard-{i:05d}-{token}",
                                 pure=False): i for i, item in enumerate(items)}
        try:
            for fut in as_completed(futures):
                yield futures[fut], fut.result()
        finally:
            client.cancel(list(futures))  # an interrupted map leaves no task running

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None


def make_executor(spec: Any = None) -> tuple[Executor, bool]:
    """An executor from a name (``"serial"``, ``"dask"``), a config node (``executor.*``) or an
    :class:`Executor`; returns ``(executor, owned)``: ``owned`` when this call created it (the
    caller closes it)."""
    if spec is None:
        return SerialExecutor(), True
    if isinstance(spec, Executor):
        return spec, False
    if isinstance(spec, str):
        name, opts = spec, {}
    else:
        opts = dict(spec.items()) if hasattr(spec, "items") else dict(vars(spec))
        name = opts.pop("name", "serial")
    if name not in EXECUTORS:
        raise ExecutorError(f"unknown executor {name!r}; expected {choices_text(EXECUTORS)}")
    if name == "serial":
        return SerialExecutor(), True
    keep = ("address", "n_workers", "threads_per_worker", "cluster", "jobs")
    unknown = sorted(set(opts) - set(keep))
    if unknown:
        raise ExecutorError(f"unknown executor option(s) {unknown}; expected some of {list(keep)}")
    return DaskExecutor(**opts), True


__all__ = ["EXECUTORS", "DaskExecutor", "Executor", "ExecutorError", "SerialExecutor", "make_executor"]

