"""What runs on the cluster: a job's task, and the board its progress goes to.

Both are plain module-level code that Ray wraps at run time (``ray.remote``), so the
workers import them from the installed ``vbench_ray``, like the job's plugins.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vbench.api import JobOutcome, JobReporter

#: (key, phase, done, total), as :data:`vbench.api.ProgressSink` takes it.
Message = tuple[str, str, int, int]


class ProgressBoard:
    """An actor holding each job's latest progress until the driver drains it.

    Tasks post to it without waiting (a retried job starts its count again); the driver
    takes everything posted since its last look, one message per job.
    """

    def __init__(self) -> None:
        self._latest: dict[str, tuple[str, int, int]] = {}

    def post(self, key: str, phase: str, done: int, total: int) -> None:
        self._latest[key] = (phase, done, total)

    def drain(self) -> list[Message]:
        messages = [(key, *progress) for key, progress in self._latest.items()]
        self._latest.clear()
        return messages


class BoardReporter:
    """The job reporter a task hands ``run_job``: fire-and-forget posts to the board."""

    def __init__(self, board: Any, key: str) -> None:
        self.board, self.key = board, key

    def __call__(self, phase: str, done: int, total: int) -> None:
        self.board.post.remote(self.key, phase, done, total)


def run_job_task(run_job: Callable[[Any, JobReporter], JobOutcome], job: Any,
                 board: Any) -> JobOutcome:
    """One job in a Ray worker (its BLAS threads set by the task's environment)."""
    return run_job(job, BoardReporter(board, job.key))
