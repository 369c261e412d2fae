"""The ``ray`` executor: one Ray task per job, outcomes and progress back to vbench.

vbench's process (the one that calls :meth:`RayExecutor.run`, and alone writes the
results store) spawns a Ray driver process (:mod:`vbench_ray.driver`), hands it a job
each time it asks (taking a job claims it in the store, so it is taken only when a CPU
is free for it) and calls ``on_outcome`` and ``on_progress`` with what comes back.
Each task returns its job's :class:`~vbench.api.JobOutcome`: metrics, series and
artifact bytes travel back through Ray's object store and the pipe, with no shared
filesystem. A worker process or node that dies has its task rerun by Ray
(``max_retries``); the head going away, or the driver dying with it, stops the run with
a :class:`~vbench.api.ComponentError` naming the cluster.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import time
from collections.abc import Callable, Iterable, Iterator
from multiprocessing.connection import Connection, wait
from typing import Any

from vbench.api import (
    ComponentError,
    Executor,
    ExecutorContext,
    JobOutcome,
    JobReporter,
    JobT,
    ProgressSink,
)
from vbench_ray.driver import driver_main
from vbench_ray.params import RayParams
from vbench_ray.session import HeadWatch

#: How long a stopped driver may take to hand back what had finished and leave.
STOP_TIMEOUT_S = 30.0


class RayExecutor(Executor):
    """Runs each job as a Ray task, on a local Ray or a cluster (``address``)."""

    def __init__(self, params: RayParams | None = None,
                 context: ExecutorContext | None = None) -> None:
        self.params = params or RayParams()
        self.context = context or ExecutorContext()

    def run(self, jobs: Iterable[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        taken = iter(jobs)
        first = next(taken, None)
        if first is None:  # nothing to run: no Ray started
            return
        address = self.params.address or os.environ.get("RAY_ADDRESS")
        where = f"the Ray cluster at {address}" if address else "the local Ray"
        _Link(where, self.params.head_timeout_s, on_outcome, on_progress).run(
            first, taken, (self.params, max(1, self.context.workers), run_job))


class _Link:
    """vbench's end of the pipe to the driver process."""

    def __init__(self, where: str, head_timeout_s: float,
                 on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        self.where, self.head_timeout_s = where, head_timeout_s
        self.on_outcome, self.on_progress = on_outcome, on_progress
        self.finished = False
        self.watch: HeadWatch | None = None  # once the driver says where the head is
        self.unfinished = 0

    def run(self, first: Any, jobs: Iterator[Any], args: tuple[Any, ...]) -> None:
        context = multiprocessing.get_context("spawn")
        here, there = context.Pipe()
        process = context.Process(target=driver_main, args=(there, *args), daemon=True,
                                  name="vbench-ray-driver")
        process.start()
        there.close()
        try:
            here.send(("jobs", [first], False))
            self.unfinished = 1
            while not self.finished:
                ready = wait([here, process.sentinel], timeout=1.0)
                if here in ready:  # messages first: it may have sent some, then died
                    self._receive(here, jobs, process)
                elif process.sentinel in ready:
                    raise self._died(process)
                if self.watch is not None and not self.finished:
                    self.watch.check(self.unfinished)  # Ray's tasks die with their driver
        except KeyboardInterrupt:
            self._stop(here, process)
            raise
        except ComponentError:
            process.kill()  # a driver cut off from its head would hang
            raise
        finally:
            process.join(timeout=STOP_TIMEOUT_S)
            if process.is_alive():
                process.kill()
            here.close()

    def _receive(self, connection: Connection, jobs: Iterator[Any], process: Any) -> None:
        try:
            message = connection.recv()
        except (EOFError, OSError):  # its end closed: it died, or is about to
            raise self._died(process) from None
        kind = message[0]
        if kind == "want":
            given = []
            for _ in range(message[1]):
                job = next(jobs, None)
                if job is None:
                    break
                given.append(job)
            connection.send(("jobs", given, len(given) < message[1]))
            self.unfinished += len(given)
        elif kind == "outcome":
            self.unfinished -= 1
            self.on_outcome(message[1])
        elif kind == "progress":
            self.on_progress(*message[1:])
        elif kind == "failed":
            self.finished = True
            raise ComponentError(message[1])
        elif kind == "done":
            self.finished = True
        elif kind == "head":
            self.where = message[2]
            self.watch = HeadWatch(message[2], message[1], self.head_timeout_s)

    def _died(self, process: Any) -> ComponentError:
        process.join(timeout=5.0)
        return ComponentError(
            f"ray executor: the Ray driver process for {self.where} died (exit code "
            f"{process.exitcode}): Ray ends its driver when the node it is on, or the "
            f"cluster's head, is gone. The finished jobs were handed back; rerun on a live "
            f"cluster to run the rest")

    def _stop(self, connection: Connection, process: Any) -> None:
        """Ctrl-C: have the driver hand back what had finished, cancel the rest, leave."""
        with contextlib.suppress(OSError):
            connection.send(("stop",))
        deadline = time.monotonic() + STOP_TIMEOUT_S
        with contextlib.suppress(OSError, ComponentError, EOFError):
            while not self.finished and time.monotonic() < deadline:
                ready = wait([connection, process.sentinel], timeout=1.0)
                if connection in ready:
                    self._receive(connection, iter(()), process)
                elif process.sentinel in ready:
                    return
