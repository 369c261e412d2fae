"""Steps per second of each classical baseline on its own window (pytest-benchmark)."""

from __future__ import annotations

import numpy as np
import pytest

from vbench.api import ControllerContext
from vbench.testing import Viewer
from vbench_classic import (
    Correlation,
    CorrelationParams,
    PhaseCorrelation,
    PhaseParams,
    ZDFParams,
    ZeroDisparityFilter,
)
from vbench_planar import PlanarBackend


@pytest.mark.benchmark(group="classic")
@pytest.mark.parametrize(("cls", "params"), [(Correlation, CorrelationParams),
                                             (PhaseCorrelation, PhaseParams),
                                             (ZeroDisparityFilter, ZDFParams)],
                         ids=["correlation", "phase", "zdf"])
def test_controller_step(benchmark, natural, cls, params) -> None:  # type: ignore[no-untyped-def]
    sequence = np.random.SeedSequence(0)
    controller = cls(params(), ControllerContext(np.random.default_rng(sequence), sequence))
    backend = PlanarBackend()
    backend.set_stimulus(natural.textures[3], 1.0)
    backend.set_vergence(backend.target_vergence_deg() + 2.0)
    frame = Viewer(backend, controller.observation_size).observe()
    benchmark(controller.act, frame, False)
