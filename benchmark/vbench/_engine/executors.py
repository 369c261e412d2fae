"""The built-in executors: in-process (serial) and a local pool of worker processes.

Registered through the entry point ``executors`` like any plugin. The pool's workers are
spawned fresh, run one BLAS thread each and one job at a time, ignore Ctrl-C (the parent
handles it), and send progress and outcomes through a pipe of their own (no lock shared
between workers, so a worker killed mid-message harms no other). Each worker is the parent's own
process object with the job it was given, so a worker that dies outright (a segfault, an
OOM kill) names its job: that job alone is retried once in a fresh worker, then failed
with the worker's exit status; every other job carries on.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import pickle
import signal
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

from vbench.api import THREAD_VARIABLES as THREAD_VARIABLES
from vbench.api import (
    Executor,
    ExecutorContext,
    ExecutorRegistrar,
    JobOutcome,
    JobReporter,
    JobT,
    NoParams,
    ProgressSink,
)
from vbench.hookspecs import hookimpl

#: How many times a job whose worker died is run again before it is failed.
RETRIES_AFTER_DEATH = 1


class SerialExecutor(Executor):
    """Runs the jobs one after another in this process."""

    in_process = True

    def __init__(self, params: NoParams | None = None,
                 context: ExecutorContext | None = None) -> None:
        self.context = context or ExecutorContext()

    def run(self, jobs: Iterable[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        for job in jobs:
            def reporter(phase: str, done: int, total: int, key: str = job.key) -> None:
                on_progress(key, phase, done, total)
            on_outcome(run_job(job, reporter))


# --- the worker side ---------------------------------------------------------------------------

class _PipeReporter:
    """Sends ("progress", phase, done, total) to the parent; a worker whose parent has died
    (killed outright) stops at its next report instead of running on as an orphan."""

    def __init__(self, connection: Connection, parent: int) -> None:
        self.connection, self.parent = connection, parent

    def __call__(self, phase: str, done: int, total: int) -> None:
        if os.getppid() != self.parent:
            os._exit(1)
        self.connection.send(("progress", phase, done, total))


def _unwind(signum: int, frame: object) -> None:
    """SIGTERM (the parent's interrupt) unwinds the running job, so its components close
    (a robot's eyes stop) before the worker exits."""
    raise SystemExit(128 + signum)


def _worker_main(connection: Connection, parent: int) -> None:
    """Run the jobs the parent sends, one at a time, until it sends None or goes away."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _unwind)
    while True:
        try:
            task = connection.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        run_job, job = task
        try:
            outcome = run_job(job, _PipeReporter(connection, parent))
            connection.send(("outcome", outcome))
        except (BrokenPipeError, OSError):
            return


# --- the parent side ----------------------------------------------------------------------------

@dataclass
class _Worker:
    process: Any
    connection: Connection
    job: Any = None


def _exit_status(code: int | None) -> str:
    if code is None:
        return "an unknown status"
    if code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit code {code}"


class ProcessPoolExecutor(Executor):
    """Runs jobs in ``workers`` spawned processes; a dead worker fails only its own job."""

    def __init__(self, params: NoParams | None = None,
                 context: ExecutorContext | None = None) -> None:
        self.context = context or ExecutorContext(workers=os.cpu_count() or 1)

    def run(self, jobs: Iterable[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        pool = _Pool(max(1, self.context.workers), run_job, on_outcome, on_progress)
        saved = {name: os.environ.get(name) for name in THREAD_VARIABLES}
        os.environ.update({name: "1" for name in THREAD_VARIABLES})  # the workers inherit it
        try:
            pool.run(iter(jobs))
        finally:
            pool.close()
            for name, value in saved.items():
                if value is None:
                    os.environ.pop(name, None)
                else:
                    os.environ[name] = value


class _Pool:
    """The parent's bookkeeping: which worker runs which job, and what to do when one ends."""

    def __init__(self, size: int, run_job: Callable[..., JobOutcome],
                 on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        self.size, self.run_job = size, run_job
        self.on_outcome, self.on_progress = on_outcome, on_progress
        self.context = multiprocessing.get_context("spawn")
        self.workers: list[_Worker] = []
        self.retry: list[Any] = []
        self.deaths: dict[str, int] = {}

    def run(self, jobs: Iterator[Any]) -> None:
        exhausted = False
        while True:
            while len(self.busy()) < self.size and (self.retry or not exhausted):
                job = self.retry.pop(0) if self.retry else next(jobs, None)
                if job is None:
                    exhausted = True
                    break
                self.start(job)
            if not self.busy():
                return
            self.wait_once()

    def busy(self) -> list[_Worker]:
        return [worker for worker in self.workers if worker.job is not None]

    def start(self, job: Any) -> None:
        idle = next((w for w in self.workers if w.job is None and w.process.is_alive()), None)
        if idle is None:
            parent_end, child_end = self.context.Pipe()
            process = self.context.Process(target=_worker_main, args=(child_end, os.getpid()),
                                           daemon=True)
            process.start()
            child_end.close()
            idle = _Worker(process, parent_end)
            self.workers.append(idle)
        idle.job = job
        try:
            idle.connection.send((self.run_job, job))
        except (BrokenPipeError, OSError):  # it died between two jobs: its job is this one
            self.died(idle)

    def wait_once(self) -> None:
        busy = self.busy()
        ready = wait([w.connection for w in busy] + [w.process.sentinel for w in busy],
                     timeout=1.0)
        for worker in busy:
            if worker.connection in ready:
                self.receive(worker)
            elif worker.process.sentinel in ready:
                self.died(worker)

    def receive(self, worker: _Worker) -> None:
        """Read what a worker sent: progress, or its job's outcome (which frees it)."""
        try:
            message = worker.connection.recv()
        except (EOFError, OSError, pickle.UnpicklingError):  # it died mid-message
            self.died(worker)
            return
        if message[0] == "progress":
            self.on_progress(worker.job.key, *message[1:])
            return
        worker.job = None
        self.on_outcome(message[1])

    def died(self, worker: _Worker) -> None:
        """A worker ended with a job: retry that job once, then fail it; replace the worker."""
        job, worker.job = worker.job, None
        worker.process.join(timeout=5)
        status = _exit_status(worker.process.exitcode)
        worker.connection.close()
        self.workers.remove(worker)
        self.deaths[job.key] = self.deaths.get(job.key, 0) + 1
        if self.deaths[job.key] > RETRIES_AFTER_DEATH:
            self.on_outcome(JobOutcome(job.key, error=(
                f"WorkerDied: the worker process running this job died ({status}), "
                f"{self.deaths[job.key]} times: a crash in native code, or out of memory?")))
        else:
            self.retry.append(job)

    def close(self) -> None:
        """Stop every worker (those running a job are terminated: an interrupt)."""
        for worker in self.workers:
            if worker.job is None and worker.process.is_alive():
                with contextlib.suppress(BrokenPipeError, OSError):
                    worker.connection.send(None)
        for worker in self.workers:
            if worker.job is not None:
                worker.process.terminate()
        for worker in self.workers:
            worker.process.join(timeout=5)
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join(timeout=5)
            worker.connection.close()
        self.workers.clear()


@hookimpl
def vbench_register_executors(register: ExecutorRegistrar) -> None:
    register("serial", SerialExecutor, params=NoParams,
             description="one job after another, in this process")
    register("process", ProcessPoolExecutor, params=NoParams,
             description="a local pool of spawned worker processes (--jobs N)")
