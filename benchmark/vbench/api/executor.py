"""What an executor runs and hands back: jobs by key, progress, and each job's outcome."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, Generic, Protocol

from typing_extensions import TypeVar


class JobReporter(Protocol):
    """Where a running job reports its progress (iterations done of a phase)."""

    def __call__(self, phase: str, done: int, total: int) -> None: ...


class RunnableJob(Protocol):
    """What an executor needs to know of a job: its key (and it must pickle)."""

    @property
    def key(self) -> str: ...


#: What a job's outcome carries when it succeeds (a bare ``JobOutcome``: anything).
ResultT = TypeVar("ResultT", default=Any)


@dataclass(frozen=True)
class JobOutcome(Generic[ResultT]):
    """What an executor hands back for one job: a result or an error."""

    key: str
    result: ResultT | None = None
    error: str | None = None
    traceback: str | None = None


#: ``on_progress(key, phase, done, total)``.
ProgressSink = Callable[[str, str, int, int], None]

#: The environment variables an executor sets to "1" in its workers before they import
#: numpy or numba: one job, one thread (results must not depend on the executor).
#: ``pinned_variables()`` (:mod:`vbench.numerics`) adds the environment that pins this
#: machine's numeric kernels: an executor whose workers do not inherit the driver's
#: environment passes it to them, so a seed gives the same numbers on every node.
THREAD_VARIABLES: tuple[str, ...] = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                     "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")

JobT = TypeVar("JobT", bound=RunnableJob)


class Executor(ABC):
    """Runs jobs and hands back each outcome as soon as it is known.

    ``run_job(job, reporter)`` never raises for a failing job (it returns an outcome with
    the error); it must run with one BLAS thread. An executor that runs jobs in this
    process (``in_process = True``) is given a ``run_job`` bound to the caller's plugin
    registry; others rebuild the registry from the installed entry points in each worker.
    """

    in_process: bool = False

    @abstractmethod
    def run(self, jobs: Iterable[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        """Call ``run_job`` for every job; report each outcome exactly once, and progress.

        Take a job from ``jobs`` only when a worker is free to run it: taking it claims it
        in the results store (several runs of one scenario split its jobs that way).
        ``on_outcome`` is called in the caller's process. On KeyboardInterrupt, stop
        promptly, hand back what had finished, and re-raise.
        """
