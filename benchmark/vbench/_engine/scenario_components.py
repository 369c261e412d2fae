"""The one path by which a scenario's components are checked against a registry: a
component's name and its plugin's parameter model, a texture set's name and parameters,
and its images (each set built once per scenario, for the checks a build makes and the
test's coverage).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from vbench._engine import startfiles
from vbench._engine.jobs import TextureSetChoice
from vbench._engine.schema import ComponentConfig
from vbench._host.plugins import ComponentKind, Registry
from vbench._host.textures import load_texture_set, scene_set_problems, texture_choice
from vbench._host.validation import describe_errors
from vbench.api import Params
from vbench.errors import ComponentError

#: Whether a missing start file will be produced before the scenario runs (by an earlier
#: scenario of the same command): then it is not an error yet.
Produced = Callable[[Path], bool]


class ComponentChecker:
    """Checks components against ``registry``, collecting every problem in
    :attr:`problems` (as ``location: message`` lines)."""

    def __init__(self, registry: Registry, produced: Produced | None = None) -> None:
        self.registry = registry
        self.produced = produced
        self.problems: list[str] = []
        self._sizes: dict[str, int] = {}  # texture set reference -> how many textures

    def params(self, kind: ComponentKind, location: str, name: str, raw: Mapping[str, Any],
               runs: int | None = None) -> Params | None:
        """A component's validated parameters (None: a problem was noted); with ``runs``
        its start files must exist for that many seeds."""
        try:
            spec = self.registry.get(kind, name)
        except ComponentError as exc:
            self.problems.append(f"{location}.name: {exc}")
            return None
        try:
            params = spec.validate(dict(raw))
        except ValidationError as exc:
            self.problems.extend(describe_errors(exc, spec.params,
                                                 prefix=(*location.split("."), "params")))
            return None
        self.problems.extend(scene_set_problems(self.registry, params, location))
        if runs is not None:
            self._start_files(location, params, runs)
        return params

    def _start_files(self, location: str, params: Params, runs: int) -> None:
        absent: dict[str, list[str]] = {}
        for key, path in startfiles.missing(params, runs):
            if self.produced is None or not self.produced(Path(path)):
                absent.setdefault(key, []).append(path)
        for key, paths in absent.items():
            more = f" (and {len(paths) - 1} more of the {runs} seeds)" if len(paths) > 1 else ""
            self.problems.append(f"{location}.params.{key}: no such file: {paths[0]}{more}")

    def texture_set(self, location: str, reference: str | ComponentConfig | Mapping[str, Any]
                    ) -> tuple[TextureSetChoice, int] | None:
        """A texture set's choice and size (None: a problem was noted)."""
        try:
            choice = texture_choice(self.registry, reference, location)
            size = self._sizes.get(choice.reference)
            if size is None:
                size = self._sizes[choice.reference] = len(load_texture_set(self.registry,
                                                                            choice))
        except (ComponentError, ValidationError, TypeError) as exc:
            self.problems.append(f"{location}: {exc}")
            return None
        return choice, size
