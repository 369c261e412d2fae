"""A worker that dies outright (os._exit, SIGKILL) fails only its own job, after one retry;
every other job in flight beside it finishes, and the run never raises."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from support import ScriptedJob, run_scripted_job

from vbench._engine.executors import ProcessPoolExecutor
from vbench.api import ExecutorContext, JobOutcome

DEATHS = ("start", "after-progress", "kill")


def script(seed: int, folder: Path) -> list[ScriptedJob]:
    """24 jobs, a third of them killing their worker at a random point, in random order."""
    rng = np.random.default_rng(seed)
    jobs = []
    for index in range(24):
        die = str(rng.choice(DEATHS)) if rng.random() < 0.33 else None
        jobs.append(ScriptedJob(f"job{index}", index, float(rng.uniform(0.0, 0.15)), die,
                                str(folder)))
    return jobs


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(4))
def test_deaths_at_any_point_fail_only_their_jobs(seed: int, tmp_path: Path) -> None:
    jobs = script(seed, tmp_path)
    outcomes: list[JobOutcome] = []
    progress: list[tuple[str, str, int, int]] = []
    ProcessPoolExecutor(context=ExecutorContext(workers=2)).run(
        jobs, run_scripted_job, outcomes.append, lambda *m: progress.append(m))
    by_key = {}
    for outcome in outcomes:
        assert outcome.key not in by_key, f"{outcome.key} handed back twice"
        by_key[outcome.key] = outcome
    assert sorted(by_key) == sorted(job.key for job in jobs)
    for job in jobs:
        outcome = by_key[job.key]
        attempts = len(list(tmp_path.glob(f"{job.key}.*")))
        if job.die is None:
            assert outcome.error is None and outcome.result == 2 * job.value, job
            assert attempts == 1, f"innocent {job.key} was run {attempts} times"
        else:
            assert outcome.result is None and attempts == 2, job
            status = {"start": "exit code 7", "after-progress": "exit code 9",
                      "kill": "signal SIGKILL"}[job.die]
            assert outcome.error is not None and f"died ({status}), 2 times" in outcome.error
    assert {key for key, *_ in progress} <= {job.key for job in jobs}


def test_the_workers_are_reused_across_jobs(tmp_path: Path) -> None:
    """Each worker pays its imports once: 8 jobs on 2 workers run in 2 processes."""
    jobs = [ScriptedJob(f"job{index}", index, 0.01, None, str(tmp_path)) for index in range(8)]
    outcomes: list[JobOutcome] = []
    ProcessPoolExecutor(context=ExecutorContext(workers=2)).run(
        jobs, run_scripted_job, outcomes.append, lambda *m: None)
    assert sorted(o.result for o in outcomes) == [2 * job.value for job in jobs]
    workers = {path.read_text() for path in tmp_path.glob("job*.0")}
    assert len(workers) == 2, workers


def test_an_interrupt_lets_a_running_job_clean_up(tmp_path: Path) -> None:
    """Ctrl-C terminates the workers that run a job; each unwinds its job (a backend
    closes: the iCub's eyes stop) before it exits, instead of dying where it stood."""
    job = ScriptedJob("long", 1, sleep_s=60.0, attempts=str(tmp_path))

    def interrupt(key: str, phase: str, done: int, total: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ProcessPoolExecutor(context=ExecutorContext(workers=1)).run(
            [job], run_scripted_job, lambda outcome: None, interrupt)
    assert (tmp_path / "closed-long").exists()
