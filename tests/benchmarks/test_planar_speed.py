"""Speed of what the eyes see: planar stereo observations of the controller windows.

Run with ``pytest tests/benchmarks --benchmark-enable``; figures go to the notes, no
wall-clock assert here.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from vbench.testing import Viewer
from vbench_perturbations import CameraRotation, GaussianBlur
from vbench_planar import PlanarBackend

WINDOW = (128, 128)  # the AEC's coarse window, which holds its fine window


def observe_loop(natural, perturbations=()):  # type: ignore[no-untyped-def]
    backend = PlanarBackend()
    eyes = Viewer(backend, WINDOW, perturbations)
    rng = np.random.default_rng(0)
    stimuli = itertools.cycle([(natural.textures[i % len(natural)], d, v) for i, (d, v) in
                               enumerate(zip(rng.uniform(0.5, 2.0, 64), rng.uniform(1, 16, 64),
                                             strict=True))])
    counter = itertools.count()

    def step() -> None:
        if next(counter) % 10 == 0:
            texture, depth, vergence = next(stimuli)
            backend.set_stimulus(texture, depth)
            backend.set_vergence(vergence)
        backend.set_vergence(backend.vergence_deg + 0.5)  # every step moves the eyes
        eyes.observe()
    return step, backend


@pytest.mark.benchmark(group="planar")
def test_stereo_observation(benchmark, natural) -> None:  # type: ignore[no-untyped-def]
    step, _ = observe_loop(natural)
    benchmark(step)


@pytest.mark.benchmark(group="planar")
def test_stereo_observation_at_target(benchmark, natural) -> None:  # type: ignore[no-untyped-def]
    """Near the target (the trained regime): the window stays on the plane."""
    backend = PlanarBackend()
    eyes = Viewer(backend, WINDOW)
    backend.set_stimulus(natural.textures[0], 1.2)
    target = backend.target_vergence_deg()
    offsets = itertools.cycle([-0.5, 0.0, 0.5])

    def step() -> None:
        backend.set_vergence(target + next(offsets))
        eyes.observe()
    benchmark(step)


@pytest.mark.benchmark(group="planar")
def test_stereo_observation_with_tilt(benchmark, natural) -> None:  # type: ignore[no-untyped-def]
    camera = PlanarBackend().camera
    step, _ = observe_loop(natural, [CameraRotation(camera, tilt_deg=6.0)])
    benchmark(step)


@pytest.mark.benchmark(group="planar")
def test_stereo_observation_with_blur(benchmark, natural) -> None:  # type: ignore[no-untyped-def]
    step, _ = observe_loop(natural, [GaussianBlur(4.0)])
    benchmark(step)
