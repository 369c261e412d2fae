"""Reference policies to name as ``function``: for checks and as examples of the contract."""

from __future__ import annotations

import numpy as np

from vbench.api import PAPER_ACTIONS_DEG
from vbench.observation_layout import Observation

#: The index of the zero action in vbench.api.PAPER_ACTIONS_DEG.
HOLD = PAPER_ACTIONS_DEG.index(0.0)


def hold(observation: Observation) -> int:
    """Never move the eyes."""
    return HOLD


def brighter_right(observation: Observation) -> float:
    """A toy continuous policy: converge by the right window's brightness excess, deg."""
    stereo = observation["coarse"] if isinstance(observation, dict) else observation
    return float(np.clip(8.0 * (stereo[1].mean() - stereo[0].mean()), -8.0, 8.0))
