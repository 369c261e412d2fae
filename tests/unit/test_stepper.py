"""The protocol stepper: stimuli drawn on past a schedule, insult changes that a jump
skips, what a move reports, and how commands are counted and checked."""

from __future__ import annotations

import numpy as np
import pytest

from vbench._engine.observation import Eyes, ScheduledPerturbation
from vbench._engine.schedules import InsultSchedule
from vbench._engine.schema import TrainConfig
from vbench._engine.stepper import Moved, ProtocolStepper
from vbench._engine.stimuli import StimulusStream, make_schedule
from vbench.api import ComponentError, TextureSet
from vbench_perturbations import CameraRotation
from vbench_planar import PlanarBackend

CONFIG = TrainConfig(iterations=40)


def test_a_drawn_stream_draws_schedule_after_schedule(natural: TextureSet) -> None:
    stream = StimulusStream.drawn(CONFIG, natural, np.random.default_rng(5))
    rng = np.random.default_rng(5)
    first, second = (make_schedule(CONFIG, len(natural), rng) for _ in range(2))
    depths = [stream.at(index).depth_m for index in range(8)]
    assert depths == [*first.depths_m, *second.depths_m]
    bounded = StimulusStream(first, natural)
    assert bounded.at(3).vergence_deg == first.vergences_deg[3]
    with pytest.raises(IndexError, match="past the phase's schedule"):
        bounded.at(4)


def stepper(natural: TextureSet, training: bool = True) -> ProtocolStepper:
    backend = PlanarBackend()
    pan = CameraRotation(backend.camera, pan_deg=3.0)
    scheduled = ScheduledPerturbation("pan", pan, InsultSchedule(onset=15, offset=32))
    eyes = Eyes(backend, [scheduled], (16, 16))
    schedule = make_schedule(CONFIG, len(natural), np.random.default_rng(2))
    return ProtocolStepper(backend, eyes, StimulusStream(schedule, natural),
                           training=training)


def test_a_move_reports_a_new_stimulus_and_a_switch_of_the_insults(
        natural: TextureSet) -> None:
    steps = stepper(natural)
    assert steps.begin(0) == Moved(new_stimulus=True, insults_switched=False)
    assert steps.error_deg == steps.raw_error_deg
    moves = [steps.advance() for _ in range(39)]
    assert [i + 1 for i, m in enumerate(moves) if m.insults_switched] == [15, 32]
    assert [i + 1 for i, m in enumerate(moves) if m.new_stimulus] == [10, 20, 30]
    assert steps.raw_error_deg == steps.error_deg


def test_a_change_a_jump_skips_takes_effect_at_the_next_move(natural: TextureSet) -> None:
    steps = stepper(natural)
    steps.begin(0)
    moved = steps.next_stimulus()
    assert moved.new_stimulus and not moved.insults_switched
    assert steps.next_stimulus().insults_switched  # iteration 20: the onset at 15 is past
    assert steps.raw_error_deg - steps.error_deg == pytest.approx(3.0, abs=0.02)
    held = stepper(natural, training=False)  # the test: the offset has come
    held.begin(0)
    assert not held.advance().insults_switched and held.error_deg == held.raw_error_deg


def test_the_next_stimulus_can_be_left_to_the_next_move(natural: TextureSet) -> None:
    steps = stepper(natural)
    steps.begin(0)
    for _ in range(9):
        steps.advance()
    assert not steps.advance(show_stimulus=False).new_stimulus
    assert steps.iteration == 10 and steps.stimulus == 0
    assert steps.next_stimulus().new_stimulus and steps.stimulus == 1


def test_commands_out_of_range_are_counted_and_non_finite_ones_refused(
        natural: TextureSet) -> None:
    steps = stepper(natural)
    steps.begin(0)
    low, high = steps.backend.vergence_limits
    steps.command(high - steps.backend.vergence_deg + 1.0)
    steps.command(-1e6)
    steps.command(0.0)
    assert steps.backend.vergence_deg == low
    assert (steps.counts.clipped, steps.counts.beyond_range) == (2, 1)
    assert steps.counts.largest_change_deg == 1e6
    with pytest.raises(ComponentError, match="nan at iteration 0"):
        steps.command(float("nan"))
