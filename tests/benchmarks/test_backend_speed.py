"""Speed of what the eyes see, per backend: stereo observations of the controller windows.

An observation is what a controller of the paper gets each step: the coarse 128 px and
the fine 72 px central windows of both eyes (the fine one cut from the coarse render,
as the AEC does), after the eyes moved. Run with
``pytest tests/benchmarks/test_backend_speed.py --benchmark-enable``; goals (2 cores,
llvmpipe with one thread): mujoco >= 500 / s, pybullet >= 100 / s. No wall-clock assert.
On a busy machine add ``--benchmark-timer=time.process_time``: the process' CPU time
(llvmpipe's threads included) is what the backend would take alone. The means include
the first sight of each texture (planar's pyramids, pybullet's texture loads).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator

import numpy as np
import pytest
from support import require

from vbench._host.plugins import Registry
from vbench.api import Backend, BackendContext, Box, TextureSet
from vbench.testing import Viewer
from vbench_perturbations import CameraRotation

require("mujoco", "mujoco")
require("pybullet", "pybullet")

COARSE, FINE = 128, 72
ROUNDS = 400  # 40 stimuli: texture swaps and depth changes count in the mean


@pytest.fixture(params=["planar", "mujoco", "pybullet"])
def backend(request: pytest.FixtureRequest, registry: Registry) -> Iterator[Backend]:
    spec = registry.get("backend", request.param)
    seed = np.random.SeedSequence(0)
    built: Backend = spec.factory(spec.validate({}),
                                  BackendContext(np.random.default_rng(seed), seed))
    yield built
    built.close()


def observe_loop(backend: Backend, natural: TextureSet,
                 perturbations: tuple[CameraRotation, ...] = ()) -> Callable[[], None]:
    eyes = Viewer(backend, (COARSE, COARSE), perturbations)
    inner = Box((COARSE - FINE) // 2, (COARSE - FINE) // 2, FINE, FINE)
    window = Box(0, 0, COARSE, COARSE)
    rng = np.random.default_rng(0)
    stimuli = itertools.cycle([(natural.textures[i % len(natural)], d) for i, d in
                               enumerate(rng.uniform(0.5, 2.0, 64))])
    counter = itertools.count()

    def step() -> None:
        if next(counter) % 10 == 0:  # a new stimulus every 10 steps, as in training
            texture, depth = next(stimuli)
            backend.set_stimulus(texture, depth)
            backend.set_vergence(backend.target_vergence_deg() + rng.uniform(-4.0, 4.0))
        backend.set_vergence(backend.vergence_deg + rng.choice((-0.5, 0.5)))
        frame = eyes.observe()
        window.crop(frame.left, inner)
        window.crop(frame.right, inner)
    return step


@pytest.mark.benchmark(group="backends")
def test_stereo_observation(benchmark, backend: Backend,  # type: ignore[no-untyped-def]
                            natural: TextureSet) -> None:
    benchmark.pedantic(observe_loop(backend, natural), rounds=ROUNDS, warmup_rounds=20)


@pytest.mark.benchmark(group="backends-tilt")
def test_stereo_observation_with_tilt(benchmark, backend: Backend,  # type: ignore[no-untyped-def]
                                      natural: TextureSet) -> None:
    step = observe_loop(backend, natural, (CameraRotation(backend.camera, tilt_deg=6.0),))
    benchmark.pedantic(step, rounds=ROUNDS, warmup_rounds=20)
