"""The Ray driver: a process of its own that submits the jobs and gathers their outcomes.

Ray ends a driver process outright when it loses its node's raylet (or the head's GCS
for a minute), so the driver is not the vbench process: this one runs beside it, in a
session of its own (a Ctrl-C at the terminal reaches vbench alone), and talks to it
over a pipe. It asks for jobs as CPUs come free, sends back outcomes and progress, and
on ``stop`` hands back what had finished, cancels the rest and leaves.

Messages to vbench: ``("head", (host, port) | None, where)`` once Ray is up (vbench
itself watches the head: a driver whose raylet is gone hangs in Ray's calls until Ray
ends it), ``("want", n)``, ``("outcome", JobOutcome)``, ``("progress", key, phase, done,
total)``, ``("failed", message)``, ``("done",)``. From vbench: ``("jobs", [job, ...],
exhausted)`` and ``("stop",)``.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import time
import traceback
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

from vbench.api import ComponentError, JobOutcome
from vbench_ray.params import RayParams
from vbench_ray.session import HeadWatch, RaySession, acquire
from vbench_ray.tasks import ProgressBoard, run_job_task


class Stop(Exception):
    """vbench asked the driver to stop (Ctrl-C), or went away."""


def driver_main(connection: Connection, params: RayParams, workers: int,
                run_job: Callable[..., JobOutcome]) -> None:
    """The driver process's entry point (spawned by :class:`~vbench_ray.RayExecutor`)."""
    os.setsid()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with acquire(params, workers) as session:
            connection.send(("head", session.head, session.where))
            Driver(session, params, connection).run(run_job)
        _send(connection, "done")
    except ComponentError as exc:
        _send(connection, "failed", str(exc))
    except Exception as exc:  # a bug here: say so rather than die silently
        _send(connection, "failed", f"ray executor: the driver failed: {type(exc).__name__}: "
              f"{exc}\n{traceback.format_exc()}")


def _send(connection: Connection, *message: Any) -> None:
    with contextlib.suppress(OSError):
        connection.send(message)


class Driver:
    """Submits each job it is sent as a Ray task; the loop of one run."""

    def __init__(self, session: RaySession, params: RayParams, connection: Connection) -> None:
        self.ray, self.session, self.params = session.ray, session, params
        self.connection = connection
        self.pending: dict[Any, Any] = {}  # ObjectRef -> job
        self.asked = 0  # jobs asked for and not yet sent
        self.exhausted = False
        self.board: Any = None
        self.drain: Any = None
        self.slots, self.slots_at = 1, -math.inf
        self.watch = HeadWatch(session.where, session.head, params.head_timeout_s)

    def run(self, run_job: Callable[..., JobOutcome]) -> None:
        self.board = self._start_board()
        task = self.ray.remote(run_job_task).options(
            num_cpus=self.params.num_cpus, max_retries=self.params.max_retries,
            retry_exceptions=False, runtime_env=self.session.runtime_env)
        try:
            while True:
                free = self._slots() - len(self.pending) - self.asked
                if not self.exhausted and free > 0:  # a job is taken only when it can run
                    self.connection.send(("want", free))
                    self.asked += free
                for job in self._receive(0.0 if self.pending else self.params.poll_s):
                    self.pending[task.remote(run_job, job, self.board)] = job
                if self.exhausted and not self.pending:
                    return
                self._collect(self.params.poll_s)
                self._relay()
        except Stop:
            self._collect(0.0)  # hand back what had finished, then cancel the rest
            self._cancel()
        except ComponentError:
            raise
        except Exception:  # Ray's calls fail in many ways once the head is gone
            if not self.watch.answers():
                raise self.watch.gone(len(self.pending)) from None
            self._cancel()
            raise

    def _receive(self, timeout_s: float) -> list[Any]:
        """The jobs vbench sent since the last look; raises :class:`Stop` when told to."""
        jobs: list[Any] = []
        try:
            while self.connection.poll(timeout_s):
                timeout_s = 0.0
                message = self.connection.recv()
                if message[0] == "stop":
                    raise Stop
                jobs += message[1]
                self.asked = 0 if message[2] else max(0, self.asked - len(message[1]))
                self.exhausted = self.exhausted or bool(message[2])
        except (EOFError, OSError):
            raise Stop from None  # vbench is gone
        return jobs

    def _slots(self, every_s: float = 5.0) -> int:
        """How many jobs the cluster's CPUs run at once (at least one), looked up anew
        every ``every_s`` (nodes come and go), and only right after the head answered."""
        now = time.monotonic()
        if now - self.slots_at >= every_s and self.watch.answers():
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
        """Send every outcome that is ready, waiting up to ``timeout_s`` for one."""
        refs = list(self.pending)
        if not refs:
            return
        ready, _ = self.ray.wait(refs, num_returns=1, timeout=timeout_s)
        if ready and len(refs) > 1:
            ready, _ = self.ray.wait(refs, num_returns=len(refs), timeout=0)
        for ref in ready:
            job = self.pending.pop(ref)
            self.connection.send(("outcome", self._outcome(ref, job)))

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
        """Send the progress posted since the last look, without waiting for it."""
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
        for message in messages:
            if message[0] in running:
                self.connection.send(("progress", *message))

    def _cancel(self) -> None:
        for ref in self.pending:
            with contextlib.suppress(Exception):
                self.ray.cancel(ref, force=True)
