"""A job's stored record, both ways: the JSON form its key hashes, and a typed
:class:`StoredJob` read back from it without a plugin registry.

Keys have versions. Version 2 (every new store) is the clean form: every field
explicit, ``key_version`` in it. Version 1 is the form of every store written before key
versions existed; its rules live in one place, :func:`version1_form` (and the label of
:func:`version1_label`), so those stores read and resume with their old keys. A store
says which version its jobs are keyed at (:mod:`vbench._engine.results`); a stored form says it
too (no ``key_version``: version 1).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

from vbench._engine.schedules import InsultSchedule
from vbench._engine.schema import ProtocolConfig
from vbench.scene import SCENE_PARAM

#: The key version of the jobs of a new store.
KEY_VERSION = 2
KEY_VERSIONS = (1, 2)


def canonical_json(value: Any) -> str:
    """The one JSON text of a canonical form (sorted keys, no spaces)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def digest(value: Any, length: int = 20) -> str:
    """A stable hash (SHA-256) of a canonical form."""
    return hashlib.sha256(canonical_json(value).encode()).hexdigest()[:length]


# --- version 1: the rules of the keys written before key versions ------------------------

#: Protocol fields added after version-1 keys were published, with the behaviour jobs had
#: before them: left out of a version-1 form while they hold it, put back when read.
#: (The test's ``texture_draw`` defaults to "cycle": its test jobs carry it.)
VERSION1_OMITTED: dict[str, dict[str, object]] = {
    "train": {"enabled": True, "texture_draw": "replacement"},
    "test": {"texture_draw": "replacement"},
}


def version1_form(clean: dict[str, Any]) -> dict[str, Any]:
    """The version-1 form of a job's clean form: no ``key_version``; the protocol fields
    of :data:`VERSION1_OMITTED` left out at their old values; an insult's ``offset`` and
    ``ramp`` left out when unset; a backend's unset ``scene`` left out."""
    form = {key: value for key, value in clean.items() if key != "key_version"}
    protocol = {phase: dict(value) if isinstance(value, dict) else value
                for phase, value in form["protocol"].items()}
    for phase, omitted in VERSION1_OMITTED.items():
        for key, value in omitted.items():
            if protocol[phase].get(key) == value:
                del protocol[phase][key]
    form["protocol"] = protocol
    form["perturbations"] = [{key: value for key, value in entry.items()
                              if not (key in ("offset", "ramp") and value is None)}
                             for entry in form["perturbations"]]
    backend = form["backend"]
    if SCENE_PARAM in backend["params"] and backend["params"][SCENE_PARAM] is None:
        params = {key: value for key, value in backend["params"].items()
                  if key != SCENE_PARAM}
        form["backend"] = {**backend, "params": params}
    return form


def version1_label(value: Any) -> str:
    """A version-1 label of a swept value that reads like another: the first 8 hex digits
    of the SHA-1 of Python's default JSON form."""
    return hashlib.sha1(json.dumps(value, sort_keys=True).encode()).hexdigest()[:8]


def _stored_protocol_v1(dump: dict[str, Any]) -> dict[str, Any]:
    phases = {phase: dict(dump.get(phase, {})) for phase in ("train", "test")}
    for phase, omitted in VERSION1_OMITTED.items():
        for key, value in omitted.items():
            phases[phase].setdefault(key, value)
    return {**dump, **phases}


# --- every version ----------------------------------------------------------------------

def versioned_form(clean: dict[str, Any]) -> dict[str, Any]:
    """A job's stored form at the version its clean form names."""
    version = clean["key_version"]
    if version == 1:
        return version1_form(clean)
    if version == 2:
        return clean
    raise ValueError(f"key version {version!r}: this vbench knows {KEY_VERSIONS}")


def variant_label(value: Any, key_version: int) -> str:
    """The label of a swept value that reads like another (part of its condition id)."""
    if key_version == 1:
        return version1_label(value)
    return digest(value, 8)


def form_version(form: dict[str, Any]) -> int:
    """The key version of a stored form."""
    return int(form.get("key_version", 1))


@dataclass(frozen=True)
class StoredComponent:
    """A component by name with its parameters as stored (JSON: not validated again)."""

    name: str
    params: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "params": self.params}


@dataclass(frozen=True)
class StoredPerturbation(StoredComponent):
    """An insult as stored, with its schedule."""

    schedule: InsultSchedule = field(default_factory=InsultSchedule)

    def to_json(self) -> dict[str, Any]:
        return {**super().to_json(), **self.schedule.to_json()}


@dataclass(frozen=True)
class StoredController(StoredComponent):
    """A controller as stored, with its label in the scenario."""

    label: str = ""

    def to_json(self) -> dict[str, Any]:
        return {**super().to_json(), "label": self.label}


#: A texture set as a job names it: ``"name"``, ``"name:VALUE"`` or a table.
TextureReference = str | StoredComponent


def _texture_json(reference: TextureReference) -> Any:
    return reference if isinstance(reference, str) else reference.to_json()


def _texture(entry: Any) -> TextureReference:
    return entry if isinstance(entry, str) else StoredComponent(entry["name"],
                                                                dict(entry.get("params", {})))


@dataclass(frozen=True)
class StoredTextures:
    train: TextureReference
    test: TextureReference

    def reference(self, role: str) -> TextureReference:
        return self.train if role == "train" else self.test


@dataclass(frozen=True)
class StoredJob:
    """A job as stored: what ran, typed, read without the plugins."""

    key_version: int
    scenario: str
    condition: str
    backend: StoredComponent
    textures: StoredTextures
    protocol: ProtocolConfig
    perturbations: tuple[StoredPerturbation, ...]
    controller: StoredController
    root_seed: int
    seed_index: int

    @property
    def label(self) -> str:
        """The controller's label in the scenario."""
        return self.controller.label

    def form(self) -> dict[str, Any]:
        """The stored form again (what the key hashes)."""
        return versioned_form({
            "key_version": self.key_version, "scenario": self.scenario,
            "condition": self.condition, "backend": self.backend.to_json(),
            "textures": {"train": _texture_json(self.textures.train),
                         "test": _texture_json(self.textures.test)},
            "protocol": self.protocol.model_dump(mode="json"),
            "perturbations": [item.to_json() for item in self.perturbations],
            "controller": self.controller.to_json(),
            "seed": {"root": self.root_seed, "index": self.seed_index}})

    @property
    def key(self) -> str:
        return digest(self.form())

    def without_seed(self) -> dict[str, Any]:
        """The stored form but the seed: what the seeds of one variant share."""
        return {key: value for key, value in self.form().items() if key != "seed"}


def decode_job(form: dict[str, Any]) -> StoredJob:
    """A stored form, typed (what a version leaves out: its default)."""
    version = form_version(form)
    if version not in KEY_VERSIONS:
        raise ValueError(f"key version {version!r}: this vbench knows {KEY_VERSIONS}")
    protocol = form["protocol"] if version > 1 else _stored_protocol_v1(form["protocol"])
    controller = form["controller"]
    return StoredJob(
        version, str(form["scenario"]), str(form["condition"]),
        StoredComponent(form["backend"]["name"], dict(form["backend"]["params"])),
        StoredTextures(_texture(form["textures"]["train"]),
                       _texture(form["textures"]["test"])),
        ProtocolConfig.model_validate(protocol),
        tuple(StoredPerturbation(entry["name"], dict(entry["params"]),
                                 InsultSchedule.from_json(entry))
              for entry in form["perturbations"]),
        StoredController(controller["name"], dict(controller["params"]),
                         str(controller["label"])),
        int(form["seed"]["root"]), int(form["seed"]["index"]))
