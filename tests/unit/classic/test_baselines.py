"""The classical baselines: they verge on clean stimuli from either side, hold on a blank
view, can be quantised to the AEC's actions, and state their calibration belief."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from vbench.api import PAPER_ACTIONS_DEG, ControllerContext, Texture
from vbench.testing import Viewer
from vbench_classic import (
    Correlation,
    CorrelationParams,
    PhaseCorrelation,
    PhaseParams,
    ZDFParams,
    ZeroDisparityFilter,
)
from vbench_classic.command import CommandParams, VergenceCommand
from vbench_planar import PlanarBackend

BASELINES = [(Correlation, CorrelationParams), (PhaseCorrelation, PhaseParams),
             (ZeroDisparityFilter, ZDFParams)]
IDS = ["correlation", "phase", "zdf"]


def context() -> ControllerContext:
    sequence = np.random.SeedSequence(0)
    return ControllerContext(np.random.default_rng(sequence), sequence)


def closed_loop(controller, texture: Texture, depth: float, start: float,  # type: ignore[no-untyped-def]
                steps: int = 9) -> list[float]:
    backend = PlanarBackend()
    eyes = Viewer(backend, controller.observation_size)
    backend.set_stimulus(texture, depth)
    backend.set_vergence(start)
    errors = []
    for step in range(steps):
        change = controller.act(eyes.observe(), step == 0)
        backend.set_vergence(backend.vergence_deg + change)
        errors.append(backend.vergence_deg - backend.target_vergence_deg())
    return errors


@pytest.mark.parametrize(("cls", "params"), BASELINES, ids=IDS)
@pytest.mark.parametrize("offset", [-5.0, -2.0, -0.6, 0.7, 3.0, 8.0])
def test_converges_on_clean_stimuli_from_both_sides(holdout, cls, params,  # type: ignore[no-untyped-def]
                                                    offset: float) -> None:
    controller = cls(params(), context())
    for texture, depth in zip(holdout.textures, (0.5, 0.8, 1.1, 1.5, 2.0), strict=True):
        start = PlanarBackend().camera.target_vergence_deg(depth) + offset
        if not 0.0 <= start <= 20.0:
            continue
        errors = closed_loop(controller, texture, depth, start)
        assert abs(errors[-1]) < 0.2, (texture.name, depth, offset, errors)
        assert abs(errors[2]) < 0.5  # within a few steps


@pytest.mark.parametrize(("cls", "params"), BASELINES, ids=IDS)
def test_holds_still_on_a_textureless_stimulus(cls, params) -> None:  # type: ignore[no-untyped-def]
    blank = Texture("blank", np.full((256, 256), 0.5, np.float32))
    controller = cls(params(), context())
    errors = closed_loop(controller, blank, 1.0, 9.0, steps=4)
    assert errors == [errors[0]] * 4  # never moved
    assert controller.last_confidence < controller.params.min_confidence


@pytest.mark.parametrize(("cls", "params"), BASELINES, ids=IDS)
def test_the_quantised_variant_emits_only_the_eleven_actions(natural, cls, params) -> None:  # type: ignore[no-untyped-def]
    controller = cls(params(quantize=True), context())
    backend = PlanarBackend()
    eyes = Viewer(backend, controller.observation_size)
    rng = np.random.default_rng(0)
    seen = set()
    for i in range(60):
        backend.set_stimulus(natural.textures[i % len(natural)], float(rng.uniform(0.5, 2)))
        backend.set_vergence(float(rng.uniform(0, 20)))
        seen.add(controller.act(eyes.observe(), True))
    assert seen <= set(PAPER_ACTIONS_DEG) and len(seen) > 3


def test_a_wrong_focal_length_belief_mis_scales_the_command() -> None:
    """A calibrated method trusts its model: believe f twice too long, move half as far."""
    true = VergenceCommand(CommandParams())
    wrong = VergenceCommand(CommandParams(focal_px=514.0))
    assert true(-4.486, 1.0) == pytest.approx(1.0, abs=1e-3)  # f tan(1 deg) px under
    assert wrong(-4.486, 1.0) == pytest.approx(0.5, abs=1e-3)
    assert true(40.0, 1.0) == -8.0  # clipped at the step limit
    assert true(3.0, 0.1) == 0.0  # below min_confidence: hold
    assert VergenceCommand(CommandParams(gain=0.5))(-4.486, 1.0) == pytest.approx(0.5, 1e-3)


def test_parameters_are_validated() -> None:
    with pytest.raises(ValidationError):
        CorrelationParams(search=0)
    with pytest.raises(ValidationError):
        PhaseParams(window=4)
    with pytest.raises(ValidationError):
        CommandParams(focal_px=-1.0)
    assert Correlation(CorrelationParams(template=16, search=20), context()
                       ).observation_size == (56, 16)
