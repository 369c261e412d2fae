"""The built-in executors: in-process (serial) and a local process pool.

Registered through the same hook a third-party executor (e.g. Ray) uses. Workers of
the pool are spawned fresh, run one BLAS thread each, ignore Ctrl-C (the parent
handles it) and report progress through a queue.
"""

from __future__ import annotations

import concurrent.futures as futures
import multiprocessing
import os
import queue
import signal
import threading
from collections.abc import Callable, Sequence
from multiprocessing.managers import SyncManager
from typing import Any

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

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "NUMBA_NUM_THREADS")


class SerialExecutor(Executor):
    """Runs the jobs one after another in this process."""

    in_process = True

    def __init__(self, params: NoParams | None = None,
                 context: ExecutorContext | None = None) -> None:
        self.context = context or ExecutorContext()

    def run(self, jobs: Sequence[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        for job in jobs:
            def reporter(phase: str, done: int, total: int, key: str = job.key) -> None:
                on_progress(key, phase, done, total)
            on_outcome(run_job(job, reporter))


class _QueueReporter:
    """A picklable progress reporter that sends (key, phase, done, total) to the parent.

    A worker whose parent has died (killed outright) stops at its next report instead
    of running on as an orphan.
    """

    def __init__(self, channel: Any, key: str) -> None:
        self.channel, self.key = channel, key

    def __call__(self, phase: str, done: int, total: int) -> None:
        if os.getppid() != _parent.get("pid", os.getppid()):
            os._exit(1)
        self.channel.put((self.key, phase, done, total))


_parent: dict[str, int] = {}


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _parent["pid"] = os.getppid()


def _run_in_worker(run_job: Callable[..., Any], job: Any, channel: Any) -> Any:
    return run_job(job, _QueueReporter(channel, job.key))


class ProcessPoolExecutor(Executor):
    """Runs jobs in ``workers`` spawned processes; a dead worker fails only its jobs."""

    def __init__(self, params: NoParams | None = None,
                 context: ExecutorContext | None = None) -> None:
        self.context = context or ExecutorContext(workers=os.cpu_count() or 1)
        self._crashes: dict[str, int] = {}

    def run(self, jobs: Sequence[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        pending = list(jobs)
        context = multiprocessing.get_context("spawn")
        saved = {name: os.environ.get(name) for name in THREAD_VARIABLES}
        os.environ.update({name: "1" for name in THREAD_VARIABLES})
        manager = SyncManager(ctx=context)
        manager.start(initializer=_worker_init)
        try:
            channel = manager.Queue()
            stop = threading.Event()
            pump = threading.Thread(target=_pump, args=(channel, on_progress, stop), daemon=True)
            pump.start()
            try:
                while pending:
                    pending = self._run_batch(pending, run_job, on_outcome, channel, context)
            finally:
                stop.set()
                pump.join(timeout=2.0)
        finally:
            manager.shutdown()
            for name, value in saved.items():
                if value is None:
                    os.environ.pop(name, None)
                else:
                    os.environ[name] = value

    def _run_batch(self, jobs: list[Any], run_job: Callable[..., Any],
                   on_outcome: Callable[[JobOutcome], None], channel: Any,
                   context: Any) -> list[Any]:
        """Run until done or a worker dies; return the jobs to run again in a new pool.

        At most ``workers`` jobs are in flight, so when a worker dies the jobs in
        flight are the suspects: each is retried once, then failed.
        """
        workers = max(1, self.context.workers)
        pool = futures.ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                           initializer=_worker_init)
        queued = list(jobs)
        in_flight: dict[futures.Future[Any], Any] = {}
        try:
            while queued or in_flight:
                while queued and len(in_flight) < workers:
                    job = queued.pop(0)
                    in_flight[pool.submit(_run_in_worker, run_job, job, channel)] = job
                done, _ = futures.wait(in_flight, return_when=futures.FIRST_COMPLETED)
                broken = False
                for future in done:
                    try:
                        outcome = future.result()
                    except futures.process.BrokenProcessPool:
                        broken = True
                        continue
                    in_flight.pop(future)
                    on_outcome(outcome)
                if broken:
                    return self._after_crash(pool, in_flight, queued, on_outcome)
        except BaseException:
            _deliver_finished(in_flight, on_outcome)
            _terminate(pool)
            raise
        pool.shutdown(wait=True)
        return []

    def _after_crash(self, pool: futures.ProcessPoolExecutor,
                     in_flight: dict[futures.Future[Any], Any], queued: list[Any],
                     on_outcome: Callable[[JobOutcome], None]) -> list[Any]:
        _terminate(pool)
        retry = []
        for job in in_flight.values():
            self._crashes[job.key] = self._crashes.get(job.key, 0) + 1
            if self._crashes[job.key] > 1:
                on_outcome(JobOutcome(job.key, error="a worker process died while running "
                                      "this job, twice (a crash in native code?)"))
            else:
                retry.append(job)
        return retry + queued


def _deliver_finished(in_flight: dict[futures.Future[Any], Any],
                      on_outcome: Callable[[JobOutcome], None]) -> None:
    """Hand back the jobs that finished just before an interruption, so none is lost."""
    for future in list(in_flight):
        if future.done() and not future.cancelled() and future.exception() is None:
            in_flight.pop(future)
            on_outcome(future.result())


def _terminate(pool: futures.ProcessPoolExecutor) -> None:
    processes = getattr(pool, "_processes", None) or {}
    pool.shutdown(wait=False, cancel_futures=True)
    for process in list(processes.values()):
        process.terminate()


def _pump(channel: Any, on_progress: ProgressSink, stop: threading.Event) -> None:
    while not stop.is_set():
        try:
            message = channel.get(timeout=0.1)
        except queue.Empty:
            continue
        except (EOFError, OSError):
            return
        on_progress(*message)


@hookimpl
def vbench_register_executors(register: ExecutorRegistrar) -> None:
    register("serial", SerialExecutor, params=NoParams,
             description="one job after another, in this process")
    register("process", ProcessPoolExecutor, params=NoParams,
             description="a local pool of spawned worker processes (--jobs N)")
