"""What an interrupted run does: SIGTERM as Ctrl-C, and the one line the app ends with.

Every command line of the project exits 130 on Ctrl-C or SIGTERM with one line on stderr; the
app (:mod:`zubov_exp.__main__`) adds the stage that stopped and what a rerun starts from.
"""

from __future__ import annotations

import contextlib
import signal
from typing import Iterator, Sequence

#: the exit code of an interrupted command (128 + SIGINT), as a shell reports it
INTERRUPTED = 130


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt inside the block, so that the run ends KILLED."""
    def handler(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class StageInterrupted(KeyboardInterrupt):
    """A Ctrl-C / SIGTERM that stopped the app's stage ``stage``, after the stages ``done``
    finished. Still a KeyboardInterrupt (the MLflow run ends KILLED, the app exits 130); it only
    adds what :func:`interrupt_message` tells the user."""

    def __init__(self, stage: str, done: Sequence[str] = ()):
        super().__init__(stage)
        self.stage = stage
        self.done = list(done)


#: what an interrupted run keeps: the stages write their files when they finish, Algorithm 1
#: each shard as it finishes (zubov_exp.data.shards), and a rerun starts from those files
KEPT = "finished data and Algorithm 1's finished shards are kept, the same command resumes"


def interrupt_message(exc: BaseException) -> str:
    """The one line an interrupted app run ends with: the stage it stopped (when one ran),
    the stages it had finished and what a rerun starts from."""
    if isinstance(exc, StageInterrupted):
        done = f" (after {', '.join(exc.done)})" if exc.done else ""
        return f"interrupted: stage {exc.stage} stopped{done}; {KEPT}"
    return f"interrupted; {KEPT}"
