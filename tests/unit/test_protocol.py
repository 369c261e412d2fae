"""The stimulus schedule and the phase loop: what is measured when, and the onsets."""

from __future__ import annotations

import numpy as np
import pytest

from vbench._engine.observation import Eyes, ScheduledPerturbation
from vbench._engine.protocol import make_schedule, run_phase
from vbench._engine.schedules import InsultSchedule
from vbench._engine.schema import EvalConfig, TrainConfig
from vbench.api import Controller, StereoFrame
from vbench_perturbations import CameraRotation
from vbench_planar import PlanarBackend


class Scripted(Controller):
    """Returns the given changes in turn and remembers what it was shown."""

    observation_size = (16, 16)

    def __init__(self, changes: list[float]) -> None:
        self.changes = changes
        self.calls: list[tuple[bool, tuple[int, int]]] = []
        self.training: list[bool] = []

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        self.calls.append((new_stimulus, frame.shape))
        return self.changes[(len(self.calls) - 1) % len(self.changes)]

    def set_training(self, training: bool) -> None:
        self.training.append(training)

    def diagnostics(self) -> dict[str, float]:
        return {"calls": float(len(self.calls))}


def test_schedule_follows_the_periods_and_ranges() -> None:
    config = TrainConfig(iterations=1000, stimulus_period=10, texture_period=50)
    schedule = make_schedule(config, 24, np.random.default_rng(0))
    assert schedule.depths_m.shape == (100,)
    assert np.all((schedule.depths_m >= 0.5) & (schedule.depths_m <= 2.0))
    assert np.all(schedule.vergences_deg == np.round(schedule.vergences_deg))
    assert schedule.vergences_deg.min() >= 1 and schedule.vergences_deg.max() <= 16
    textures = schedule.textures.reshape(20, 5)
    assert np.all(textures == textures[:, :1])  # a texture lasts 5 stimuli
    assert len(set(schedule.textures)) > 5


def test_schedule_is_reproducible_and_uniform_resets_can_be_chosen() -> None:
    config = EvalConfig(integer_initial_vergence=False, initial_vergence=(2.0, 3.0))
    a = make_schedule(config, 5, np.random.default_rng(4))
    b = make_schedule(config, 5, np.random.default_rng(4))
    np.testing.assert_array_equal(a.depths_m, b.depths_m)
    assert np.all((a.vergences_deg >= 2.0) & (a.vergences_deg <= 3.0))
    assert not np.all(a.vergences_deg == np.round(a.vergences_deg))


def _drawn(schedule_textures: np.ndarray, per_texture: int) -> np.ndarray:
    return schedule_textures[::per_texture]


def test_the_test_shows_every_texture_before_any_repeats() -> None:
    config = EvalConfig(iterations=2000, texture_period=100)  # 20 draws from 9 textures
    assert config.texture_draw == "cycle"
    for seed in range(20):
        drawn = _drawn(make_schedule(config, 9, np.random.default_rng(seed)).textures, 10)
        assert drawn.shape == (20,)
        assert sorted(drawn[:9]) == list(range(9))
        assert sorted(drawn[9:18]) == list(range(9))
        assert len(set(drawn[18:])) == 2


def test_the_default_test_shows_the_whole_holdout_set_whatever_the_seed() -> None:
    """1,000 iterations with a texture every 200: 5 draws, the 5 held-out images each once
    (drawn with replacement, seed 2014 showed only 4 of them)."""
    for seed in (2013, 2014, 0, 1):
        drawn = _drawn(make_schedule(EvalConfig(), 5, np.random.default_rng(seed)).textures, 20)
        assert sorted(drawn) == [0, 1, 2, 3, 4]


def test_training_still_draws_with_replacement() -> None:
    config = TrainConfig(iterations=1000, texture_period=10)
    assert config.texture_draw == "replacement"
    drawn = make_schedule(config, 24, np.random.default_rng(0)).textures
    assert len(set(drawn[:24])) < 24  # independent draws repeat within a round


def test_phase_records_the_error_before_each_action(natural) -> None:  # type: ignore[no-untyped-def]
    backend = PlanarBackend()
    config = TrainConfig(iterations=30)
    schedule = make_schedule(config, len(natural), np.random.default_rng(1))
    controller = Scripted([1.0])
    eyes = Eyes(backend, [], controller.observation_size)
    record = run_phase(backend, eyes, controller, natural, schedule, training=True)
    for stimulus in range(3):
        target = backend.camera.target_vergence_deg(schedule.depths_m[stimulus])
        start = schedule.vergences_deg[stimulus]
        expected = [min(start + k, 20.0) - target for k in range(10)]  # +1 per step, clipped
        np.testing.assert_allclose(record.errors[10 * stimulus:10 * stimulus + 10], expected,
                                   atol=1e-4)
    np.testing.assert_array_equal(record.errors, record.raw_errors)
    assert [new for new, _ in controller.calls] == ([True] + [False] * 9) * 3
    assert controller.calls[0][1] == (16, 16) and controller.training == [True]
    np.testing.assert_array_equal(record.diagnostics["calls"], np.arange(1, 31))


def test_a_perturbation_strikes_at_its_onset_and_acts_throughout_the_test(natural) -> None:  # type: ignore[no-untyped-def]
    backend = PlanarBackend()
    pan = CameraRotation(backend.camera, pan_deg=3.0)
    eyes = Eyes(backend, [ScheduledPerturbation("pan", pan, InsultSchedule(25))], (16, 16))
    schedule = make_schedule(TrainConfig(iterations=40), len(natural), np.random.default_rng(2))
    record = run_phase(backend, eyes, Scripted([0.0]), natural, schedule, training=True)
    shift = record.raw_errors - record.errors  # target - alpha*
    np.testing.assert_allclose(shift[:25], 0.0, atol=1e-5)
    assert np.all(shift[25:] == pytest.approx(3.0, abs=0.02))
    test = run_phase(backend, eyes, Scripted([0.0]), natural,
                     make_schedule(EvalConfig(iterations=20), len(natural),
                                   np.random.default_rng(3)), training=False)
    assert np.all((test.raw_errors - test.errors) == pytest.approx(3.0, abs=0.02))


def test_progress_is_reported(natural) -> None:  # type: ignore[no-untyped-def]
    backend = PlanarBackend()
    seen: list[tuple[int, int]] = []
    schedule = make_schedule(TrainConfig(iterations=1200), len(natural),
                             np.random.default_rng(0))
    run_phase(backend, Eyes(backend, [], None), Scripted([0.0]), natural, schedule,
              training=True, progress=lambda done, total: seen.append((done, total)))
    assert seen[0] == (1, 1200) and seen[-1] == (1200, 1200) and len(seen) == 4
