"""The landscape probe: offsets, the resting point of a command curve, and a real probe."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbench._engine.observation import Eyes, ScheduledPerturbation
from vbench._engine.schedules import InsultSchedule
from vbench._reporting.landscape import (
    Landscape,
    offsets_from_text,
    probe_landscape,
    settling_offset,
)
from vbench.api import ControllerContext, TextureSet
from vbench_classic import Correlation, CorrelationParams
from vbench_perturbations import CameraRotation
from vbench_planar import PlanarBackend


def test_offsets_include_both_ends_and_bad_text_is_named() -> None:
    assert np.allclose(offsets_from_text("-1:1:0.5"), [-1.0, -0.5, 0.0, 0.5, 1.0])
    assert np.allclose(offsets_from_text("0:0:1"), [0.0])
    for bad in ("1:2", "a:b:c", "1:0:0.5", "-1:1:0", "0:1e9:1e-3"):
        with pytest.raises(ValueError, match="offsets"):
            offsets_from_text(bad)


def test_the_resting_point_is_the_downward_crossing_nearest_zero() -> None:
    x = np.arange(-4.0, 4.5, 1.0)
    assert settling_offset(x, -(x - 0.5)) == pytest.approx(0.5)  # linear, between samples
    dead_band = np.array([3, 2, 1, 0, 0, 0, -1, -2, -3], dtype=float)
    assert settling_offset(x, dead_band) == pytest.approx(0.0)  # middle of the zero run
    two = np.array([1, -1, -1, 1, 1, 1, 1, -1, -1], dtype=float)  # rests at -3.5 and +2.5
    assert settling_offset(x, two) == pytest.approx(2.5)
    assert math.isnan(settling_offset(x, x))  # pushes away everywhere: no resting point
    assert math.isnan(settling_offset(x, -np.ones_like(x)))  # always diverging


def test_the_mean_is_over_stimuli_complete_at_every_offset() -> None:
    values = np.array([[1.0, 2.0, 3.0], [np.nan, 10.0, 10.0], [3.0, 4.0, 5.0]])
    found = Landscape(np.array([-1.0, 0.0, 1.0]), {"e": values})
    assert found.complete("e").tolist() == [True, False, True]
    assert found.mean("e").tolist() == [2.0, 3.0, 4.0]
    empty = Landscape(np.array([0.0]), {"e": np.array([[np.nan]])})
    assert np.isnan(empty.mean("e")).all()


def correlation() -> Correlation:
    sequence = np.random.SeedSequence(0)
    return Correlation(CorrelationParams(),
                       ControllerContext(np.random.default_rng(sequence), sequence))


def test_a_calibrated_baseline_commands_minus_the_offset(holdout: TextureSet) -> None:
    backend = PlanarBackend()
    controller = correlation()
    eyes = Eyes(backend, [], controller.observation_size)
    offsets = offsets_from_text("-2:2:0.5")
    found = probe_landscape(backend, eyes, controller, holdout, [0.5, 1.0], offsets)
    assert set(found.values) == {"command_deg", "confidence", "disparity_px"}
    assert found.values["command_deg"].shape == (2 * len(holdout), len(offsets))
    assert np.allclose(found.mean("command_deg"), -offsets, atol=0.1)
    assert abs(settling_offset(offsets, found.mean("command_deg"))) < 0.05


def test_offsets_are_from_the_compensated_target_and_unreachable_ones_are_nan(
        holdout: TextureSet) -> None:
    backend = PlanarBackend()
    controller = correlation()
    pan = ScheduledPerturbation("pan", CameraRotation(backend.camera, pan_deg=2.0),
                                InsultSchedule(10**9))
    eyes = Eyes(backend, [pan], controller.observation_size)
    offsets = np.array([-6.0, 0.0])  # at 2 m the target is ~2 + 2 deg: -6 is beyond parallel
    found = probe_landscape(backend, eyes, controller, holdout, [2.0], offsets)
    commands = found.values["command_deg"]
    assert np.isnan(commands[:, 0]).all() and not found.complete("command_deg").any()
    assert np.allclose(commands[:, 1], 0.0, atol=0.1)  # the pan acts (onset ignored)
