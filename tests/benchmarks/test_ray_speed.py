"""Speed of the ray executor: parallel efficiency on 1 and 2 CPUs, and its per-job
overhead against the local process pool.

Run with ``pytest tests/benchmarks/test_ray_speed.py --benchmark-enable -s``: the figures
are printed and kept in the benchmark's ``extra_info`` (no wall-clock assert: the
machine is shared). With benchmarks disabled (the default) each test runs a few short
jobs through each executor once, to keep the measuring code working.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("ray", reason="needs the extra [ray]: pip install -e '.[ray]'")


from support import write_scenario

from vbench._engine.executors import ProcessPoolExecutor
from vbench._engine.job_run import execute
from vbench._engine.scenario import load_scenario
from vbench._host.plugins import default_registry
from vbench.api import ExecutorContext, JobOutcome, NoParams
from vbench_ray import RayExecutor, RayParams

pytestmark = pytest.mark.cluster

SCENARIO = """
[scenario]
name = "ray-speed"
seeds = {seeds}
seed = 9

[backend]
name = "planar"

[protocol.train]
iterations = {iterations}

[protocol.test]
iterations = 200

[[controllers]]
name = "{controller}"
{params}
"""
AEC_PARAMS = "params = { bases = 48, coarse_levels = 1 }"


def jobs(folder: Path, seeds: int, iterations: int, controller: str = "aec") -> list[Any]:
    text = SCENARIO.format(seeds=seeds, iterations=iterations, controller=controller,
                           params=AEC_PARAMS if controller == "aec" else "")
    path = write_scenario(folder, text, f"{controller}-{seeds}-{iterations}.toml")
    return load_scenario(path, default_registry()).jobs()


def wall_s(executor: Any, todo: list[Any]) -> float:
    outcomes: list[JobOutcome] = []
    started = time.perf_counter()
    executor.run(iter(todo), execute, outcomes.append, lambda *message: None)
    elapsed = time.perf_counter() - started
    assert len(outcomes) == len(todo) and all(o.error is None for o in outcomes), outcomes
    return elapsed


def ray(cpus: int) -> RayExecutor:
    return RayExecutor(RayParams(), ExecutorContext(workers=cpus))


def pool(cpus: int) -> ProcessPoolExecutor:
    return ProcessPoolExecutor(NoParams(), ExecutorContext(workers=cpus))


@pytest.mark.benchmark(group="ray")
def test_ray_efficiency_on_1_and_2_cpus(benchmark, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """8 AEC jobs (planar, 1,000 iterations each) on 1, then 2 CPUs of a local Ray:
    efficiency = speed-up / CPUs, with Ray's start-up and without it; and the process
    pool's on the same jobs, the ceiling the machine allows at the time."""
    if benchmark.disabled:  # one local Ray, two short jobs
        benchmark.pedantic(wall_s, (ray(2), jobs(tmp_path, 2, 200, "random")), rounds=1)
        return
    todo = jobs(tmp_path, 8, 1000)
    empty = jobs(tmp_path, 1, 100, "random")
    figures: dict[str, float] = {}

    def measure() -> None:
        figures["start_s"] = wall_s(ray(1), empty)  # a local Ray up and down, one tiny job
        figures["one_cpu_s"] = wall_s(ray(1), todo)
        figures["two_cpus_s"] = wall_s(ray(2), todo)
        figures["pool_one_cpu_s"] = wall_s(pool(1), todo)  # the same machine's ceiling
        figures["pool_two_cpus_s"] = wall_s(pool(2), todo)

    benchmark.pedantic(measure, rounds=1, iterations=1)
    speed_up = figures["one_cpu_s"] / figures["two_cpus_s"]
    work = [figures[name] - figures["start_s"] for name in ("one_cpu_s", "two_cpus_s")]
    figures.update(efficiency=speed_up / 2, efficiency_without_start=work[0] / work[1] / 2,
                   pool_efficiency=figures["pool_one_cpu_s"] / figures["pool_two_cpus_s"] / 2,
                   load_average=os.getloadavg()[0])
    benchmark.extra_info.update(figures)
    print({name: round(value, 3) for name, value in figures.items()})


@pytest.mark.benchmark(group="ray")
def test_ray_per_job_overhead_against_the_pool(benchmark, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Short jobs (the random policy, 1,000 iterations) on 2 CPUs, 4 and 24 of them: the
    slope of wall time over jobs is the cost of a job; Ray's minus the pool's is its
    per-job overhead (the intercepts are each one's start-up)."""
    if benchmark.disabled:  # two short jobs through each executor
        short = jobs(tmp_path, 2, 200, "random")
        benchmark.pedantic(lambda: [wall_s(make(2), short) for make in (ray, pool)], rounds=1)
        return
    counts = (4, 24)
    few, many = (jobs(tmp_path, count, 1000, "random") for count in counts)
    figures: dict[str, float] = {}

    def measure() -> None:
        for name, make in (("ray", ray), ("pool", pool)):
            short, long = wall_s(make(2), few), wall_s(make(2), many)
            figures[f"{name}_per_job_s"] = (long - short) / (counts[1] - counts[0])
            figures[f"{name}_start_s"] = short - counts[0] * figures[f"{name}_per_job_s"] / 2

    benchmark.pedantic(measure, rounds=1, iterations=1)
    figures.update(overhead_per_job_s=figures["ray_per_job_s"] - figures["pool_per_job_s"],
                   load_average=os.getloadavg()[0])
    benchmark.extra_info.update(figures)
    print({name: round(value, 4) for name, value in figures.items()})
