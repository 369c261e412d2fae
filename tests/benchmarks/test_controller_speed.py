"""One training iteration of each shipped controller on planar, and a job's fixed cost.

An iteration is what the protocol's loop does per step: render the controller's window
in both eyes, let it act (and learn), move the eyes; a new stimulus every 10 steps. The
fixed cost is what every job pays besides its iterations: ``vbench --help`` (the imports
of the command line and the plugins) and a whole 200-iteration AEC job, each in a fresh
process. ``python benchmarks/compare.py REV`` measures the same against another revision.
"""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from support import SCENARIOS, protocol_step
from threadpoolctl import threadpool_limits

from vbench._host.plugins import Registry
from vbench.api import ControllerContext, TextureSet
from vbench_planar import PlanarBackend

CONTROLLERS = ("aec", "correlation", "phase", "zdf", "random")


@pytest.mark.benchmark(group="iteration")
@pytest.mark.parametrize("name", CONTROLLERS)
def test_training_iteration(benchmark, registry: Registry, natural: TextureSet,  # type: ignore[no-untyped-def]
                            name: str) -> None:
    spec = registry.get("controller", name)
    sequence = np.random.SeedSequence(0)
    controller = spec.build(spec.validate({}),
                            ControllerContext(np.random.default_rng(sequence), sequence))
    _, step = protocol_step(PlanarBackend(), controller, natural)

    with threadpool_limits(limits=1):
        for _ in range(200):
            step()
        benchmark.pedantic(step, rounds=2000, warmup_rounds=50)


def _vbench(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "vbench", *args], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.mark.benchmark(group="fixed-cost")
def test_help(benchmark) -> None:  # type: ignore[no-untyped-def]
    benchmark.pedantic(_vbench, args=("--help",), rounds=5, warmup_rounds=1)


@pytest.mark.benchmark(group="fixed-cost")
def test_a_200_iteration_aec_job(benchmark, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    databases = (tmp_path / f"r{k}.db" for k in itertools.count())

    def job() -> None:
        _vbench("run", str(SCENARIOS / "control.toml"), "--db", str(next(databases)),
                "--jobs", "1", "--no-progress", "--set", "scenario.seeds=1",
                "--set", "protocol.train.iterations=200")
    benchmark.pedantic(job, rounds=3, warmup_rounds=1)
