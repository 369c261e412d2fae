"""Progress of a run: rich bars on a terminal, plain lines in a log (CI, nohup, a file)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

#: The longest a log goes without a status line while jobs run, seconds.
STATUS_EVERY_S = 30.0


@dataclass
class _Job:
    title: str
    started: float
    phase: str = ""
    done: int = 0
    total: int = 0
    earlier: int = 0  # iterations of the phases it has finished
    first: int = -1  # iterations done at its first report (-1: none yet)

    @property
    def progressed(self) -> int:
        return self.earlier + self.done


class ProgressView:
    """What a run shows while it runs; this base shows nothing.

    ``work`` gives each job's iterations (all its phases): the ETA then comes from the
    running jobs' current rates, not from the mean duration of the jobs done so far
    (which a batch of quick baselines before long training runs would make absurd)."""

    def __init__(self, console: Console, total: int, titles: dict[str, str],
                 work: dict[str, int] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.console, self.total, self.titles = console, total, titles
        self.work = work or {}
        self.clock = clock
        self.running: dict[str, _Job] = {}
        self.finished: set[str] = set()
        self.durations: list[float] = []

    def __enter__(self) -> ProgressView:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def update(self, key: str, phase: str, done: int, total: int) -> None:
        """A job's progress: ``done`` of ``total`` iterations of ``phase``."""
        if key in self.finished:
            return  # a late message from a job already done
        job = self.running.get(key)
        if job is None:
            job = self.running[key] = _Job(self.titles.get(key, key), self.clock())
        changed = job.phase != phase
        if changed and job.phase:
            job.earlier += job.total
        job.phase, job.done, job.total = phase, done, total
        if job.first < 0:
            job.first = job.progressed
        self.show(key, job, changed)

    def finish(self, key: str) -> None:
        """A job ended (stored as finished or failed, or taken by another process)."""
        self.finished.add(key)
        job = self.running.pop(key, None)
        if job is not None:
            self.durations.append(self.clock() - job.started)
        self.ended(key)

    def show(self, key: str, job: _Job, phase_changed: bool) -> None:
        """Draw a job's progress."""

    def ended(self, key: str) -> None:
        """Draw that a job ended."""

    def eta_s(self) -> float | None:
        """Seconds until the remaining jobs end: their iterations over the running jobs'
        summed rate when the jobs' work is known, else from the mean duration so far.

        A job's rate counts from its first report, so a worker's start-up (imports,
        compiling) before it does not make the first estimates absurd; no estimate until
        a running job has moved since."""
        unfinished = [key for key in self.titles if key not in self.finished]
        if self.work and all(key in self.work for key in unfinished):
            now = self.clock()
            rate = sum((job.progressed - job.first) / (now - job.started)
                       for job in self.running.values()
                       if now > job.started and job.progressed > job.first)
            if rate <= 0:
                return None
            left = sum(self.work[key] for key in unfinished)
            left -= sum(job.progressed for key, job in self.running.items()
                        if key in self.work)
            return max(0.0, left) / rate
        if not self.durations:
            return None
        remaining = self.total - len(self.finished)
        workers = max(1, len(self.running))
        return sum(self.durations) / len(self.durations) * remaining / workers


class BarView(ProgressView):
    """Rich progress bars: one for the jobs, one per running job."""

    def __init__(self, console: Console, total: int, titles: dict[str, str],
                 work: dict[str, int] | None = None) -> None:
        super().__init__(console, total, titles, work)
        self.progress = Progress(
            TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
            TimeElapsedColumn(), TimeRemainingColumn(), console=console, transient=True)
        self.overall = self.progress.add_task("jobs", total=total)
        self.tasks: dict[str, TaskID] = {}

    def __enter__(self) -> ProgressView:
        self.progress.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.__exit__(None, None, None)

    def show(self, key: str, job: _Job, phase_changed: bool) -> None:
        description = f"  {job.title}: {job.phase}"
        task = self.tasks.get(key)
        if task is None:
            task = self.tasks[key] = self.progress.add_task(description, total=job.total)
        self.progress.update(task, description=description, completed=job.done,
                             total=job.total)

    def ended(self, key: str) -> None:
        task = self.tasks.pop(key, None)
        if task is not None:
            self.progress.remove_task(task)
        self.progress.advance(self.overall)


class LineView(ProgressView):
    """Plain lines for a log: one when a job enters a phase, and a status line (jobs done,
    the running jobs' iterations, ETA) at most every :data:`STATUS_EVERY_S`."""

    def __init__(self, console: Console, total: int, titles: dict[str, str],
                 work: dict[str, int] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__(console, total, titles, work, clock)
        self.last_status = clock()

    def show(self, key: str, job: _Job, phase_changed: bool) -> None:
        if phase_changed:
            self.console.print(f"started {job.title}: {job.phase} ({job.total} iterations)",
                               highlight=False)
        if self.clock() - self.last_status >= STATUS_EVERY_S:
            self.status()

    def status(self) -> None:
        self.last_status = self.clock()
        running = "; ".join(f"{job.title} {job.phase} {job.done}/{job.total}"
                            for job in self.running.values())
        eta = self.eta_s()
        when = "" if eta is None else f"; about {_duration(eta)} left"
        self.console.print(f"progress: {len(self.finished)}/{self.total} jobs done"
                           + (f"; running: {running}" if running else "") + when,
                           highlight=False)


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def progress_view(console: Console, total: int, titles: dict[str, str],
                  enabled: bool, work: dict[str, int] | None = None) -> ProgressView:
    """Bars on a terminal, lines elsewhere, nothing when disabled."""
    if not enabled:
        return ProgressView(console, total, titles, work)
    if console.is_terminal:
        return BarView(console, total, titles, work)
    return LineView(console, total, titles, work)
