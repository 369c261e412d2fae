"""The ``ray`` executor: one Ray task per job, outcomes and progress back to the driver.

The driver (the process that called :meth:`RayExecutor.run`) takes a job from the
runner only when the cluster has a CPU free for it (taking a job claims it in the
results store), and submits it as a task. Each task returns its job's
:class:`~vbench.api.JobOutcome` (metrics, series and artifact bytes travel back through
Ray's object store: no shared filesystem), and only the driver calls ``on_outcome``.
Progress goes from the tasks to a :class:`~vbench_ray.tasks.ProgressBoard` actor that
the driver polls every ``poll_s``. A worker process or node that dies has its task
rerun by Ray (``max_retries``); the head going away stops the run with a
:class:`~vbench.api.ComponentError` naming it.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import time
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from vbench.api import (
    Executor,
    ExecutorContext,
    JobOutcome,
    JobReporter,
    JobT,
    ProgressSink,
)
from vbench_ray.params import RayParams
from vbench_ray.session import HeadWatch, RaySession, acquire
from vbench_ray.tasks import ProgressBoard, run_job_task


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
        with acquire(self.params, self.context.workers) as session:
            _Drive(session, self.params, on_outcome, on_progress).run(first, taken, run_job)


class _Drive:
    """The driver's loop over one run's tasks."""

    def __init__(self, session: RaySession, params: RayParams,
                 on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        self.ray, self.session, self.params = session.ray, session, params
        self.on_outcome, self.on_progress = on_outcome, on_progress
        self.pending: dict[Any, Any] = {}  # ObjectRef -> job
        self.board: Any = None
        self.drain: Any = None
        self.slots, self.slots_at = 1, -math.inf
        self.exhausted = False

    def run(self, first: Any, jobs: Iterator[Any], run_job: Callable[..., JobOutcome]) -> None:
        self.board = self._start_board()
        task = self.ray.remote(run_job_task).options(
            num_cpus=self.params.num_cpus, max_retries=self.params.max_retries,
            retry_exceptions=False, runtime_env=self.session.runtime_env)
        watch = HeadWatch(self.session.where, self.session.head, self.params.head_timeout_s)
        jobs = itertools.chain([first], jobs)
        try:
            while True:
                while not self.exhausted and len(self.pending) < self._slots():
                    job = next(jobs, None)  # taken only when a CPU is free for it
                    if job is None:
                        self.exhausted = True
                    else:
                        self.pending[task.remote(run_job, job, self.board)] = job
                if not self.pending:
                    return
                self._collect(self.params.poll_s)
                self._relay()
                watch.check(len(self.pending))
        except KeyboardInterrupt:
            self._collect(0.0)  # hand back what had finished, then cancel the rest
            self._cancel()
            raise
        except BaseException:
            self._cancel()
            raise

    def _slots(self, every_s: float = 5.0) -> int:
        """How many jobs the cluster's CPUs run at once (at least one), looked up anew
        every ``every_s`` (nodes come and go)."""
        now = time.monotonic()
        if now - self.slots_at >= every_s:
            self.slots_at = now
            with contextlib.suppress(Exception):
                cpus = float(self.ray.cluster_resources().get("CPU", 0.0))
                self.slots = max(1, math.floor(cpus / self.params.num_cpus + 1e-9))
        return self.slots

    def _start_board(self) -> Any:
        """The progress board, on the driver's node where Ray can (for short hops)."""
        options: dict[str, Any] = {"num_cpus": 0, "max_restarts": -1}
        with contextlib.suppress(Exception):
            from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

            node = self.ray.get_runtime_context().get_node_id()
            options["scheduling_strategy"] = NodeAffinitySchedulingStrategy(node, soft=True)
        return self.ray.remote(ProgressBoard).options(**options).remote()

    def _collect(self, timeout_s: float) -> None:
        """Hand back every outcome that is ready, waiting up to ``timeout_s`` for one."""
        refs = list(self.pending)
        if not refs:
            return
        ready, _ = self.ray.wait(refs, num_returns=1, timeout=timeout_s)
        if ready and len(refs) > 1:
            ready, _ = self.ray.wait(refs, num_returns=len(refs), timeout=0)
        for ref in ready:
            job = self.pending.pop(ref)
            self.on_outcome(self._outcome(ref, job))

    def _outcome(self, ref: Any, job: Any) -> JobOutcome:
        exceptions = self.ray.exceptions
        try:
            outcome = self.ray.get(ref)
        except exceptions.WorkerCrashedError:
            return JobOutcome(job.key, error=f"a Ray worker process died while running this "
                              f"job, {self.params.max_retries + 1} time(s) (a crash in "
                              f"native code, or killed?)")
        except exceptions.RayTaskError as exc:  # the task itself raised: not run_job's way
            return JobOutcome(job.key, error=f"the job's Ray task raised: "
                              f"{type(exc.cause).__name__}: {exc.cause}", traceback=str(exc))
        except exceptions.RayError as exc:  # its node died, out of memory, cancelled, ...
            return JobOutcome(job.key, error=f"Ray could not run this job: "
                              f"{type(exc).__name__}: {exc}")
        if not isinstance(outcome, JobOutcome) or outcome.key != job.key:
            return JobOutcome(job.key, error=f"the job's Ray task returned {outcome!r}, not "
                              f"the outcome of job {job.key}")
        return outcome

    def _relay(self) -> None:
        """Pass on the progress posted since the last look, without waiting for it."""
        if self.board is None:
            return
        if self.drain is None:
            self.drain = self.board.drain.remote()
            return
        ready, _ = self.ray.wait([self.drain], num_returns=1, timeout=0)
        if not ready:
            return
        try:
            messages = self.ray.get(self.drain)
        except self.ray.exceptions.RayError:
            messages = []  # the board's node died: it restarts, empty
        self.drain = self.board.drain.remote()
        running = {job.key for job in self.pending.values()}
        for key, phase, done, total in messages:
            if key in running:
                self.on_progress(key, phase, done, total)

    def _cancel(self) -> None:
        for ref in self.pending:
            with contextlib.suppress(Exception):
                self.ray.cancel(ref, force=True)
