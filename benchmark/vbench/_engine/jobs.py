"""Jobs: one run of a controller on a condition with a seed, fully resolved and typed.

A :class:`JobSpec` carries every component with its validated parameters. It is
serialised only for its key and the results store, by :meth:`JobSpec.canonical`: the
JSON form whose hash is the job's identity (so a rerun finds what is done), in the form
of its ``key_version`` (:mod:`vbench._engine.job_record`, which also reads it back).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from vbench._engine.job_record import KEY_VERSION, versioned_form
from vbench._engine.job_record import canonical_json as canonical_json
from vbench._engine.job_record import digest as digest
from vbench._engine.schedules import InsultSchedule
from vbench._engine.schema import ProtocolConfig
from vbench.api import AddedLater, Params
from vbench.api.params import marked_fields


@dataclass(frozen=True)
class Configured:
    """A component by registered name, with its validated parameters."""

    name: str
    params: Params

    def canonical(self) -> dict[str, Any]:
        return {"name": self.name, "params": keyed_params(self.params)}


def keyed_params(params: Params) -> dict[str, Any]:
    """What a job's key holds of ``params``: every field, but a field marked
    :class:`vbench.api.AddedLater` only when it differs from its default."""
    dump: dict[str, Any] = params.model_dump(mode="json")
    fields = type(params).model_fields
    for name in marked_fields(type(params), AddedLater):
        if getattr(params, name) == fields[name].get_default(call_default_factory=True):
            del dump[name]
    return dump


@dataclass(frozen=True)
class PerturbationChoice(Configured):
    """A right-camera insult and its schedule."""

    schedule: InsultSchedule = field(default_factory=InsultSchedule)

    def canonical(self) -> dict[str, Any]:
        return {**super().canonical(), **self.schedule.to_json()}


@dataclass(frozen=True)
class ControllerChoice(Configured):
    """A controller and the label that tells it apart in the scenario.

    ``seeds`` (None: the scenario's) is how many runs it gets per condition; it is not
    part of a job's identity, so changing it keeps the runs already stored.
    """

    label: str = ""
    seeds: int | None = None

    def canonical(self) -> dict[str, Any]:
        return {**super().canonical(), "label": self.label or self.name}

    @property
    def display_label(self) -> str:
        return self.label or self.name


@dataclass(frozen=True)
class TextureSetChoice(Configured):
    """A texture set; ``argument`` is the parameter that ``"name:VALUE"`` sets."""

    argument: str | None = None

    def changed(self) -> dict[str, Any]:
        """The parameters that differ from their defaults (required ones always)."""
        dump = self.params.model_dump(mode="json")
        return {key: dump[key] for key, info in type(self.params).model_fields.items()
                if info.is_required()
                or getattr(self.params, key) != info.get_default(call_default_factory=True)}

    def canonical(self) -> Any:
        """``"name"``, ``"name:VALUE"`` when only the argument is set, else a table."""
        changed = self.changed()
        if not changed:
            return self.name
        if self.argument and set(changed) == {self.argument} and isinstance(
                changed[self.argument], str):
            return f"{self.name}:{changed[self.argument]}"
        return {"name": self.name, "params": self.params.model_dump(mode="json")}

    @property
    def reference(self) -> str:
        """How to name the set in messages and tables."""
        form = self.canonical()
        return form if isinstance(form, str) else f"{self.name} {canonical_json(form['params'])}"


@dataclass(frozen=True)
class TextureChoices:
    """The training and the test texture sets."""

    train: TextureSetChoice
    test: TextureSetChoice

    def canonical(self) -> dict[str, Any]:
        return {"train": self.train.canonical(), "test": self.test.canonical()}


@dataclass(frozen=True)
class SeedChoice:
    """The scenario's root entropy and the job's seed index."""

    root: int
    index: int

    def canonical(self) -> dict[str, int]:
        return {"root": self.root, "index": self.index}


@dataclass(frozen=True)
class ConditionSpec:
    """What a condition resolves to: every section but the seed, validated."""

    backend: Configured
    textures: TextureChoices
    protocol: ProtocolConfig
    perturbations: tuple[PerturbationChoice, ...]
    controllers: tuple[ControllerChoice, ...]


@dataclass(frozen=True)
class JobSpec:
    """One run: a condition, a controller and a seed, every component resolved."""

    scenario: str
    condition: str
    backend: Configured
    textures: TextureChoices
    protocol: ProtocolConfig
    perturbations: tuple[PerturbationChoice, ...]
    controller: ControllerChoice
    seed: SeedChoice
    key_version: int = KEY_VERSION

    def canonical(self) -> dict[str, Any]:
        """The job as JSON data in the form of its key version: what its key hashes and
        the store keeps."""
        return versioned_form({
            "key_version": self.key_version, "scenario": self.scenario,
            "condition": self.condition, "backend": self.backend.canonical(),
            "textures": self.textures.canonical(),
            "protocol": self.protocol.model_dump(mode="json"),
            "perturbations": [p.canonical() for p in self.perturbations],
            "controller": self.controller.canonical(), "seed": self.seed.canonical()})

    @cached_property
    def key(self) -> str:
        """A stable hash of :meth:`canonical`: the identity used to resume."""
        return digest(self.canonical())

    @property
    def label(self) -> str:
        """The controller's label in the scenario."""
        return self.controller.display_label

    @property
    def seed_index(self) -> int:
        return self.seed.index

    @property
    def title(self) -> str:
        return f"{self.condition} / {self.label} / seed {self.seed.index}"

    @property
    def iterations(self) -> int:
        """Iterations of every phase the job runs (what its progress counts up to)."""
        train, test = self.protocol.train, self.protocol.test
        return (train.iterations if train.enabled else 0) + (test.iterations
                                                             if test.enabled else 0)


@dataclass(frozen=True)
class JobOrigin:
    """Where a result came from: the scenario file and the code's git revision."""

    scenario_file: str
    git_revision: str | None


@dataclass
class JobResult:
    """Metrics, per-iteration series and artifact files of a finished job."""

    metrics: dict[str, float]
    series: dict[str, np.ndarray]
    artifacts: dict[str, bytes] = field(default_factory=dict)
    versions: dict[str, str] = field(default_factory=dict)
    duration_s: float = 0.0
    timing: dict[str, float] = field(default_factory=dict)
