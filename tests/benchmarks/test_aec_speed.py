"""Speed of the AEC training loop and of its stages (one core: one BLAS thread).

Run with ``pytest tests/benchmarks --benchmark-enable``. The loop benchmark is one full
training iteration: planar rendering of both 128 px windows, pre-processing, both
sparse coders (pursuit, basis and Gram updates) and the actor-critic. The same loop
per backend shows what a simulator adds to a training run.
"""

from __future__ import annotations

import numpy as np
import pytest
from support import protocol_step, require
from threadpoolctl import threadpool_limits

from vbench._host.plugins import Registry
from vbench.api import Backend, BackendContext, ControllerContext
from vbench_aec import AEC, AECParams
from vbench_planar import PlanarBackend


@pytest.fixture(autouse=True)
def one_thread():  # type: ignore[no-untyped-def]
    with threadpool_limits(limits=1):
        yield


def training_loop(backend: Backend, natural, warmup: int):  # type: ignore[no-untyped-def]
    """An AEC after ``warmup`` training iterations on ``backend``, its eyes, and a step."""
    sequence = np.random.SeedSequence(0)
    aec = AEC(AECParams(), ControllerContext(np.random.default_rng(sequence), sequence))
    eyes, step = protocol_step(backend, aec, natural)
    for _ in range(warmup):
        step()
    return aec, eyes, step


@pytest.fixture
def trained(natural, request: pytest.FixtureRequest):  # type: ignore[no-untyped-def]
    """An AEC after 2,000 training iterations on planar (50 when the benchmarks are
    disabled and each runs once, as a test), its eyes, and a step function."""
    disabled = request.config.getoption("benchmark_disable")
    return training_loop(PlanarBackend(), natural, 50 if disabled else 2000)


@pytest.fixture(params=["planar", "mujoco", "pybullet"])
def any_backend(request: pytest.FixtureRequest, registry: Registry):  # type: ignore[no-untyped-def]
    if request.param != "planar":
        require(request.param, request.param)
    spec = registry.get("backend", request.param)
    seed = np.random.SeedSequence(0)
    built: Backend = spec.factory(spec.validate({}),
                                  BackendContext(np.random.default_rng(seed), seed))
    yield built
    built.close()


@pytest.mark.benchmark(group="aec-loop")
def test_training_iteration(benchmark, trained) -> None:  # type: ignore[no-untyped-def]
    _, _, step = trained
    benchmark.pedantic(step, rounds=3000, warmup_rounds=100)


@pytest.mark.benchmark(group="aec-loop-backends")
def test_training_iteration_per_backend(benchmark, any_backend, natural) -> None:  # type: ignore[no-untyped-def]
    _, _, step = training_loop(any_backend, natural, 20 if benchmark.disabled else 500)
    benchmark.pedantic(step, rounds=1000, warmup_rounds=50)


@pytest.mark.benchmark(group="aec-stages")
def test_stage_observe(benchmark, trained) -> None:  # type: ignore[no-untyped-def]
    _, eyes, _ = trained
    benchmark(eyes.observe)


@pytest.mark.benchmark(group="aec-stages")
def test_stage_preprocess(benchmark, trained) -> None:  # type: ignore[no-untyped-def]
    aec, eyes, _ = trained
    frame = eyes.observe()

    def preprocess() -> None:
        for scale, buffer in zip(aec.scales, aec._patches, strict=True):
            scale.extract(frame.left, frame.right, buffer)
    benchmark(preprocess)


@pytest.mark.benchmark(group="aec-stages")
@pytest.mark.parametrize("scale", [0, 1], ids=["coarse", "fine"])
def test_stage_encode(benchmark, trained, scale: int) -> None:  # type: ignore[no-untyped-def]
    aec, eyes, _ = trained
    frame = eyes.observe()
    patches = aec.scales[scale].extract(frame.left, frame.right, aec._patches[scale].copy())
    benchmark(aec.coders[scale].encode, patches)


@pytest.mark.benchmark(group="aec-stages")
@pytest.mark.parametrize("scale", [0, 1], ids=["coarse", "fine"])
def test_stage_learn_bases(benchmark, trained, scale: int) -> None:  # type: ignore[no-untyped-def]
    aec, eyes, _ = trained
    frame = eyes.observe()
    patches = aec.scales[scale].extract(frame.left, frame.right, aec._patches[scale].copy())
    coder = aec.coders[scale]

    def learn() -> None:
        coder.encode(patches)
        coder.learn(0.1)
    benchmark(learn)


@pytest.mark.benchmark(group="aec-stages")
def test_stage_actor_critic(benchmark, trained) -> None:  # type: ignore[no-untyped-def]
    aec, eyes, _ = trained
    state, _ = aec.encode(eyes.observe())

    def learn_and_act() -> None:
        aec.learner.learn(state, -0.5)
        aec.learner.act(state, aec.rng, greedy=False)
    benchmark(learn_and_act)
