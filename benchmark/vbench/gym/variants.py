"""The registered environments: the clean task and each of the paper's insult levels."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

NAMESPACE = "vbench"
ENTRY_POINT = "vbench.gym.env:VergenceEnv"

#: The paper's insults of the right camera: (perturbation, parameter, levels).
PAPER_INSULTS: tuple[tuple[str, str, tuple[float, ...]], ...] = (
    ("blur", "sigma", (1.0, 4.0, 16.0)),
    ("roll", "angle", (5.0, 15.0, 25.0)),
    ("tilt", "angle", (2.0, 6.0, 16.0)),
    ("pan", "angle", (2.0, 4.0)),
)


def _variants() -> dict[str, dict[str, Any]]:
    """Env id -> its registered kwargs."""
    found: dict[str, dict[str, Any]] = {f"{NAMESPACE}/Vergence-v0": {}}
    for name, parameter, levels in PAPER_INSULTS:
        for level in levels:
            insult = [{"name": name, "params": {parameter: level}}]
            found[f"{NAMESPACE}/Vergence-{name}{level:g}-v0"] = {"perturbations": insult}
    return found


VARIANTS = _variants()
ENV_IDS: tuple[str, ...] = tuple(VARIANTS)


def register_envs() -> None:
    """Register every id of :data:`ENV_IDS` with Gymnasium (again: a no-op)."""
    for env_id, kwargs in VARIANTS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=ENTRY_POINT, kwargs=kwargs)
