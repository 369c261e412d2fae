"""The runner: a scenario's jobs -> an executor -> the results store, with progress bars.

Finished jobs (same resolved config, same seed) are skipped, so rerunning an
interrupted scenario resumes it. Each outcome is stored the moment it arrives.
"""

from __future__ import annotations

import contextlib
import functools
import signal
import sqlite3
import subprocess
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from rich.console import Console
from rich.markup import escape

import vbench
from vbench._engine import metrics_catalog as catalog
from vbench._engine.job_run import execute
from vbench._engine.job_selection import JobSelection
from vbench._engine.jobs import JobOrigin, JobResult, JobSpec
from vbench._engine.progress import progress_view
from vbench._engine.results import ResultStore
from vbench._engine.scenario import Scenario
from vbench._host.plugins import Registry
from vbench.api import Executor, ExecutorContext, JobOutcome, Params
from vbench.errors import ComponentError, StorageError, VbenchError

HEADLINE_METRICS = catalog.names(catalog.HEADLINE)
#: How often a run renews its claims on the jobs in flight, seconds.
HEARTBEAT_S = 15.0


@dataclass
class RunSummary:
    """What a run of a scenario did."""

    total: int
    skipped: int
    finished: int = 0
    failed: int = 0
    elsewhere: int = 0  # claimed by another process running the same scenario

    @property
    def ok(self) -> bool:
        return self.failed == 0


def git_revision() -> str | None:
    """The git revision of the vbench checkout, ``-dirty`` if its code (not its docs or
    tests) differs from it; None outside a git checkout."""
    source = Path(vbench.__file__).resolve().parent
    try:
        head = subprocess.run(["git", "-C", str(source), "rev-parse", "HEAD"],
                              capture_output=True, text=True, timeout=10, check=True).stdout
        dirty = subprocess.run(["git", "-C", str(source.parents[1]), "status", "--porcelain",
                                "--untracked-files=no", "--", "benchmark", "plugins",
                                "pyproject.toml"], capture_output=True, text=True,
                               timeout=10, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return head.strip() + ("-dirty" if dirty.strip() else "")


def artifact_directory(store: ResultStore, job: JobSpec) -> Path:
    """Where a run's files go: beside the database, by scenario, condition, controller, seed."""
    return (store.path.parent / "artifacts" / job.scenario / job.condition / job.label
            / f"seed{job.seed.index}")


class _Claims:
    """The jobs to run, claimed in the store one by one as the executor takes them; a thread
    renews the claims of the jobs in flight. Jobs another live process claimed, or finished
    meanwhile, are passed over."""

    def __init__(self, store: ResultStore, jobs: list[JobSpec],
                 on_taken: Callable[[JobSpec], None]) -> None:
        self.store, self.jobs, self.on_taken = store, jobs, on_taken
        self.held: set[str] = set()
        self.taken_elsewhere = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._renew, daemon=True)

    def __iter__(self) -> Iterator[JobSpec]:
        for job in self.jobs:
            with _storing(self.store, job):
                claimed = self.store.claim(job.key)
            if claimed:
                with self._lock:
                    self.held.add(job.key)
                yield job
            else:
                self.taken_elsewhere += 1
                self.on_taken(job)

    def done(self, key: str) -> None:
        with self._lock:
            self.held.discard(key)

    def __enter__(self) -> _Claims:
        self._beat.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._beat.join(timeout=10)
        with self._lock:
            left = sorted(self.held)
        if left:
            with contextlib.suppress(sqlite3.Error):  # a full disk: they go stale instead
                self.store.release(left)  # interrupted: others may take them now

    def _renew(self) -> None:
        try:
            own = ResultStore(self.store.path)  # a connection of this thread's own
        except VbenchError:  # the run itself will report a store it cannot use
            return
        with own:
            while not self._stop.wait(HEARTBEAT_S):
                with self._lock:
                    keys = sorted(self.held)
                if keys:
                    with contextlib.suppress(sqlite3.Error):
                        own.renew(keys)


@contextlib.contextmanager
def _storing(store: ResultStore, job: JobSpec) -> Iterator[None]:
    """A store that cannot take a result ends the run with a clear error (what was stored
    before stays, and a rerun does the rest)."""
    try:
        yield
    except sqlite3.Error as exc:
        raise StorageError(f"{store.path}: cannot store the result of {job.title} ({exc}); "
                           f"the jobs finished before it are stored: free some space (or "
                           f"move a damaged file aside) and run the same command again") \
            from None


@contextlib.contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Hold Ctrl-C (and SIGTERM) back while a finished result is being stored."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def hold(signum: int, frame: object) -> None:
        received.append(signum)

    previous = {sig: signal.signal(sig, hold) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if received:
            raise KeyboardInterrupt


@dataclass(frozen=True)
class ExecutorChoice:
    """An executor by registered name, its validated parameters and ``--jobs``."""

    name: str = "serial"
    params: Params | None = None
    workers: int = 1


def make_executor(registry: Registry, choice: ExecutorChoice) -> Executor:
    """Build the chosen executor (its parameters default to its model's defaults)."""
    spec = registry.get("executor", choice.name)
    params = choice.params if choice.params is not None else spec.parse({}, "executor")
    executor = spec.build(params, ExecutorContext(workers=choice.workers))
    if not isinstance(executor, Executor):
        raise ComponentError(f"executor '{choice.name}' built a {type(executor).__name__}, "
                             f"not an Executor")
    return executor


def run_scenario(scenario: Scenario, store: ResultStore, registry: Registry, *,
                 executor: Executor | None = None, console: Console | None = None,
                 show_progress: bool = True) -> RunSummary:
    """Run every unfinished job of ``scenario``; store each outcome as it arrives."""
    return run_scenarios([scenario], store, registry, executor=executor, console=console,
                         show_progress=show_progress)


def run_scenarios(scenarios: Sequence[Scenario], store: ResultStore, registry: Registry, *,
                  executor: Executor | None = None, console: Console | None = None,
                  show_progress: bool = True,
                  selection: JobSelection | None = None) -> RunSummary:
    """Run every unfinished job of the scenarios (of those ``selection`` picks), as one
    batch in one executor (their jobs in order, several at a time); store each outcome as
    it arrives.

    Components are built from ``registry`` by an in-process executor, and from the
    installed entry points in the workers of any other.
    """
    runner = executor or make_executor(registry, ExecutorChoice())
    selection = selection or JobSelection()
    console = console or Console(stderr=True, soft_wrap=True)
    finished = store.finished_keys()
    summary = RunSummary(total=0, skipped=0)
    todo: list[JobSpec] = []
    provenances: dict[str, JobOrigin] = {}
    revision = git_revision()
    for scenario in scenarios:
        jobs = selection.jobs_of(scenario, store.key_version)
        mine = [job for job in jobs if job.key not in finished]
        summary.total += len(jobs)
        summary.skipped += len(jobs) - len(mine)
        shape = (f"{len(scenario.conditions)} condition(s) x controllers x "
                 f"{scenario.seeds} seed(s)" if selection.everything else
                 f"picked of {len(scenario.jobs(store.key_version))}")
        console.print(f"[bold]{scenario.name}[/]: {len(jobs)} job(s) ({shape}); "
                      f"{len(jobs) - len(mine)} already finished")
        for line in scenario.warnings:
            console.print(f"[yellow]warning[/] {escape(line)}")
        provenance = JobOrigin(scenario.path, revision)
        provenances.update((job.key, provenance) for job in mine)
        todo += mine
    if not todo:
        return summary
    run_job = functools.partial(execute, registry=registry) if runner.in_process else execute
    by_key = {job.key: job for job in todo}

    titles = {job.key: _title(job, len(scenarios)) for job in todo}
    work = {job.key: job.iterations for job in todo}
    with progress_view(console, len(todo), titles, show_progress, work) as view, \
            _Claims(store, todo, lambda job: view.finish(job.key)) as claims:

        def on_outcome(outcome: JobOutcome) -> None:
            job = by_key[outcome.key]
            title = titles[job.key]
            view.finish(job.key)
            claims.done(job.key)
            with deferred_interrupts(), _storing(store, job):
                if outcome.error is None and isinstance(outcome.result, JobResult):
                    _store_result(store, job, outcome.result, provenances[job.key], console)
                    summary.finished += 1
                    console.print(f"[green]done[/] {title}: {_headline(outcome.result)} "
                                  f"({outcome.result.duration_s:.1f} s)")
                    _warn_absurd_actions(console, job, outcome.result)
                else:
                    store.record_failed(job, provenances[job.key], outcome.error or "failed",
                                        outcome.traceback)
                    summary.failed += 1
                    console.print(f"[red]failed[/] {title}: {outcome.error}")

        runner.run(claims, run_job, on_outcome, view.update)
    summary.elsewhere = claims.taken_elsewhere
    return summary


def _title(job: JobSpec, scenarios: int) -> str:
    """A job's name in messages: its scenario too when several run together."""
    return f"{job.scenario}: {job.title}" if scenarios > 1 else job.title


def _store_result(store: ResultStore, job: JobSpec, result: JobResult,
                  provenance: JobOrigin, console: Console) -> None:
    """Write the run's files beside the database, then the run itself (its files too)."""
    if result.artifacts:
        directory = artifact_directory(store, job)
        try:
            directory.mkdir(parents=True, exist_ok=True)
            for name, data in result.artifacts.items():
                (directory / name).write_bytes(data)
        except OSError as exc:
            console.print(f"[yellow]warning[/] {job.title}: could not write its files to "
                          f"{directory} ({exc}); they are in the database")
    store.record_finished(job, result, provenance)


def _warn_absurd_actions(console: Console, job: JobSpec, result: JobResult) -> None:
    """Once per run: a controller asked for changes wider than the whole vergence range."""
    count = sum(result.metrics.get(catalog.actions_beyond_range(phase).name, 0.0)
                for phase in ("train", "test"))
    if count:
        largest = max(result.metrics.get(f"{phase}_largest_change_deg", 0.0)
                      for phase in ("train", "test"))
        console.print(f"[yellow]warning[/] {job.title}: the controller asked {count:.0f} "
                      f"time(s) for a vergence change wider than the whole range (up to "
                      f"{largest:.3g} deg); each was clipped to the limits (metrics "
                      f"*_clipped_actions, *_actions_beyond_range)")


def _headline(result: JobResult) -> str:
    parts = [f"{name}={result.metrics[name]:.3f}" for name in HEADLINE_METRICS
             if name in result.metrics]
    return ", ".join(parts)
