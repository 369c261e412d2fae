"""Fixtures of the Gymnasium tests.

``tests`` is on ``sys.path`` (pytest's ``pythonpath``), so this folder would import as a
namespace package ``gym``, which Stable-Baselines3 takes for an installed OpenAI Gym
(and fails on). ``import gym`` is made to fail here as where OpenAI Gym is absent; a
real OpenAI Gym, if installed, is left alone.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

_found = importlib.util.find_spec("gym")
if _found is not None and _found.origin in (None, "namespace") and any(
        Path(location).resolve() == HERE for location in _found.submodule_search_locations or ()):
    sys.modules["gym"] = None  # type: ignore[assignment]
