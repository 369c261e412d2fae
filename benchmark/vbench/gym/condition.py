"""What an environment simulates: one condition of a scenario, validated by vbench.

Either a scenario file and one of its conditions, or the sections inline (``backend``,
``textures``, ``protocol``, ``perturbations`` as a scenario file spells them). Both go
through :func:`vbench._engine.scenario.build_scenario`, with the random policy standing in for
the controller the environment replaces.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from vbench._engine.jobs import JobSpec
from vbench._engine.scenario import build_scenario, load_scenario
from vbench._host.plugins import Registry
from vbench._host.validation import did_you_mean
from vbench.errors import ScenarioError

#: The controller that stands in for the agent when the scenario is validated.
PLACEHOLDER = {"name": "random"}


def resolve_condition(registry: Registry, *, scenario: str | Path | None = None,
                      condition: str | None = None,
                      backend: Mapping[str, Any] | None = None,
                      textures: Mapping[str, Any] | None = None,
                      protocol: Mapping[str, Any] | None = None,
                      perturbations: Sequence[Mapping[str, Any]] | None = None,
                      seed: int = 0) -> JobSpec:
    """The job (seed index 0) of the named condition, or of the inline sections."""
    inline = {"backend": backend, "textures": textures, "protocol": protocol,
              "perturbations": perturbations}
    given = [key for key, value in inline.items() if value is not None]
    if scenario is not None:
        if given:
            raise ScenarioError(f"pass either scenario= or the inline sections, not both "
                                f"(got scenario and {', '.join(given)})")
        loaded = load_scenario(scenario, registry)
    else:
        raw: dict[str, Any] = {"scenario": {"name": "gym", "seed": seed},
                               "controllers": [dict(PLACEHOLDER)]}
        raw.update({key: _plain(value) for key, value in inline.items() if value is not None})
        loaded = build_scenario(raw, registry, source="<gymnasium kwargs>")
        if condition is not None:
            raise ScenarioError("condition= needs scenario= (a scenario file)")
    ids = [item.id for item in loaded.conditions]
    if condition is None:
        if len(ids) > 1:
            raise ScenarioError(f"{loaded.path}: the scenario has {len(ids)} conditions; "
                                f"choose one with condition= ({', '.join(ids)})")
        condition = ids[0]
    if condition not in ids:
        raise ScenarioError(f"{loaded.path}: no condition '{condition}' (it has: "
                            f"{', '.join(ids)})" + did_you_mean(condition, ids))
    return next(job for job in loaded.jobs() if job.condition == condition)


def _plain(value: Any) -> Any:
    """Mappings and sequences as the dicts and lists a parsed TOML document holds."""
    if isinstance(value, Mapping):
        return {str(key): _plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    return value
