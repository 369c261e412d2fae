"""Scenario files: TOML -> validated conditions -> jobs (condition x controller x seed).

Loading a scenario reads the file, applies ``--set`` overrides, validates the core
schema, expands ``[[conditions]]`` and the ``[sweep]`` grid into conditions with
stable ids, and lets each plugin validate its own ``params``. Any problem becomes one
:class:`~vbench.errors.ScenarioError` listing every bad key, with the file name.
"""

from __future__ import annotations

import copy
import itertools
import re
import tomllib
from collections.abc import Sequence, Set
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from vbench._engine import schedules
from vbench._engine.dotted import deep_merge, flatten, parse_assignment, set_dotted
from vbench._engine.job_record import KEY_VERSION, KEY_VERSIONS, variant_label
from vbench._engine.jobs import (
    ConditionSpec,
    Configured,
    ControllerChoice,
    JobSpec,
    PerturbationChoice,
    SeedChoice,
    TextureChoices,
    TextureSetChoice,
)
from vbench._engine.scenario_components import ComponentChecker, Produced
from vbench._engine.schedules import InsultSchedule
from vbench._engine.schema import CONDITION_SECTIONS, ComponentConfig, EvalConfig, ScenarioDocument
from vbench._host.plugins import ComponentKind, Registry
from vbench._host.validation import describe_errors, did_you_mean
from vbench.errors import ScenarioError

DEFAULT_CONDITION = "default"


@dataclass(frozen=True)
class Condition:
    """A point of the scenario's grid: its id, what it changed, and what it resolves to.

    ``ids`` holds its id at every key version (they differ only where a swept value's
    label is hashed); ``id`` is the current one.
    """

    id: str
    assignments: dict[str, Any]
    spec: ConditionSpec
    ids: dict[int, str] = field(default_factory=dict)

    def id_at(self, key_version: int) -> str:
        return self.ids.get(key_version, self.id)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario, ready to expand into jobs."""

    name: str
    path: str
    description: str
    seeds: int
    seed: int
    conditions: tuple[Condition, ...]
    overrides: tuple[str, ...] = field(default=())
    warnings: tuple[str, ...] = field(default=())

    def jobs(self, key_version: int = KEY_VERSION, *,
             conditions: Set[str] = frozenset(),
             labels: Set[str] = frozenset()) -> list[JobSpec]:
        """Every job keyed at ``key_version``, in a stable order: condition, controller,
        seed; only those of ``conditions`` (today's ids) and ``labels`` where given (the
        jobs keep their keys: a part of the scenario is a subset of the whole)."""
        return [JobSpec(scenario=self.name, condition=condition.id_at(key_version),
                        backend=condition.spec.backend, textures=condition.spec.textures,
                        protocol=condition.spec.protocol,
                        perturbations=condition.spec.perturbations, controller=controller,
                        seed=SeedChoice(self.seed, index), key_version=key_version)
                for condition in self.conditions
                if not conditions or condition.id in conditions
                for controller in condition.spec.controllers
                if not labels or controller.label in labels
                for index in range(controller.seeds or self.seeds)]

    def labels(self) -> set[str]:
        """The controller labels of every condition."""
        return {controller.label for condition in self.conditions
                for controller in condition.spec.controllers}


def read_toml(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: scenario file not found") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read scenario file: {exc}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: invalid TOML: {exc}") from None



def load_scenario(path: str | Path, registry: Registry, overrides: Sequence[str] = (),
                  produced: Produced | None = None) -> Scenario:
    """Read, override, validate and expand a scenario file."""
    source = Path(path)
    raw = read_toml(source)
    for text in overrides:
        key, value = parse_assignment(text)
        try:
            set_dotted(raw, key, value)
        except ScenarioError as exc:
            raise ScenarioError(f"{source}: --set {text}: {exc}") from None
    return build_scenario(raw, registry, source=str(source), overrides=tuple(overrides),
                          produced=produced)


def build_scenario(raw: dict[str, Any], registry: Registry, *, source: str = "<scenario>",
                   overrides: tuple[str, ...] = (), produced: Produced | None = None
                   ) -> Scenario:
    """Validate a parsed scenario document and expand it."""
    try:
        document = _validate_document(raw, source, "")
    except ScenarioError as exc:
        extra = [f"{source}: {line}" for line in _component_problems(raw, registry)]
        raise ScenarioError("\n".join(_dedupe([str(exc), *extra]))) from None
    name = document.scenario.name or _name_from(source)
    conditions = []
    seen: set[str] = set()
    problems: list[str] = []
    warnings: list[str] = []
    checker = ComponentChecker(registry, produced)  # one per scenario: each set built once
    for ids, assignments, condition_raw in _expand(raw, document, source):
        condition_id = ids[KEY_VERSION]
        where = f" [condition {condition_id}]"
        if condition_id in seen:
            raise ScenarioError(f"{source}{where}: two conditions share the id "
                                f"'{condition_id}'; name them apart")
        seen.add(condition_id)
        try:
            resolved, noted = _resolve(_validate_document(condition_raw, source, where),
                                       checker, document.scenario.seeds)
        except _Problems as exc:
            problems.extend(f"{source}{where}: {line}" for line in exc.lines)
            continue
        conditions.append(Condition(condition_id, assignments, resolved, ids))
        warnings.extend(f"{source}: {line}" for line in noted)
    if problems:
        raise ScenarioError("\n".join(_dedupe(problems)))
    header = document.scenario
    return Scenario(name, source, header.description, header.seeds, header.seed,
                    tuple(conditions), overrides, tuple(_dedupe(warnings)))


class _Problems(Exception):
    def __init__(self, lines: list[str]) -> None:
        super().__init__("\n".join(lines))
        self.lines = lines


def _validate_document(raw: dict[str, Any], source: str, where: str) -> ScenarioDocument:
    try:
        return ScenarioDocument.model_validate(raw)
    except ValidationError as exc:
        lines = describe_errors(exc, ScenarioDocument)
        unknown_sections = [key for key in raw if key not in ScenarioDocument.model_fields]
        for key in unknown_sections:
            lines = [line if not line.startswith(f"{key}: unknown key") else
                     f"{key}: unknown section" + did_you_mean(key, list(
                         ScenarioDocument.model_fields)) for line in lines]
        raise ScenarioError("\n".join(f"{source}{where}: {line}" for line in lines)) from None


def _name_from(source: str) -> str:
    """The file's stem as a safe folder name (``...toml`` gives ``scenario``, not ``..``)."""
    stem = re.sub(r"[^A-Za-z0-9_.+=,-]", "-", Path(source).stem)
    return re.sub(r"^[^A-Za-z0-9]+", "", stem) or "scenario"


# --- conditions and sweeps -------------------------------------------------------------

def _expand(raw: dict[str, Any], document: ScenarioDocument,
            source: str) -> list[tuple[dict[int, str], dict[str, Any], dict[str, Any]]]:
    """(condition id at every key version, assignments, raw document) for every point of
    the grid."""
    base = {key: value for key, value in raw.items() if key not in ("sweep", "conditions")}
    named = _named_conditions(document.conditions, source) or [(None, {})]
    grid = _sweep_grid(raw.get("sweep", {}), source)
    points = []
    for (named_id, override), point in itertools.product(named, grid):
        condition = deep_merge(copy.deepcopy(base), copy.deepcopy(override))
        for key, value, _ in point:
            try:
                set_dotted(condition, key, copy.deepcopy(value))
            except ScenarioError as exc:
                raise ScenarioError(f"{source}: sweep: {exc}") from None
        ids = {version: ",".join(part for part in (named_id, _sweep_id(point, version))
                                 if part) or DEFAULT_CONDITION for version in KEY_VERSIONS}
        changed = {key: value for key, value, _ in point}
        if named_id:
            changed = {"condition": named_id, **changed}
        points.append((ids, changed, condition))
    return points


def _named_conditions(conditions: list[dict[str, Any]],
                      source: str) -> list[tuple[str | None, dict[str, Any]]]:
    named: list[tuple[str | None, dict[str, Any]]] = []
    for index, entry in enumerate(conditions):
        entry = dict(entry)
        condition_id = entry.pop("id", None)
        if not isinstance(condition_id, str) or not re.match(r"^[A-Za-z0-9][\w.+=-]*$",
                                                             condition_id):
            raise ScenarioError(f"{source}: conditions.{index}.id: every condition needs an id "
                                f"of letters, digits and _.+=- (got {condition_id!r})")
        for key in entry:
            if key not in CONDITION_SECTIONS:
                raise ScenarioError(
                    f"{source}: conditions.{index}.{key}: a condition may override only "
                    f"{', '.join(CONDITION_SECTIONS)}" + did_you_mean(key, CONDITION_SECTIONS))
        named.append((condition_id, entry))
    return named


#: A swept value's label at every key version.
Labels = dict[int, str]


def _sweep_grid(sweep: dict[str, Any], source: str) -> list[list[tuple[str, Any, Labels]]]:
    axes = []
    for key, values in flatten(sweep):
        if key.split(".")[0] in ("scenario", "sweep", "conditions"):
            raise ScenarioError(f"{source}: sweep.{key}: cannot sweep the scenario header, "
                                f"the sweep or the conditions")
        if not isinstance(values, list) or not values:
            raise ScenarioError(f"{source}: sweep.{key}: expected a non-empty list of values")
        readable = [_format_value(value) for value in values]
        alike = len(set(readable)) < len(readable)  # tell values that read alike apart
        labels = [{version: _format_value(value, version) if not alike or
                   readable.count(label) == 1 else variant_label(value, version)
                   for version in KEY_VERSIONS}
                  for value, label in zip(values, readable, strict=True)]
        axes.append([(key, value, label) for value, label in zip(values, labels, strict=True)])
    return [list(point) for point in itertools.product(*axes)] if axes else [[]]


def _sweep_id(point: list[tuple[str, Any, Labels]], key_version: int) -> str:
    """``angle=2,sigma=4``: the last named segment of each key, or all of it if ambiguous."""
    shorts = [next((s for s in reversed(key.split(".")) if not s.isdigit()), key)
              for key, _, _ in point]
    parts = []
    for (key, _, labels), short in zip(point, shorts, strict=True):
        name = short if shorts.count(short) == 1 else key
        parts.append(f"{name}={labels[key_version]}")
    return ",".join(parts)


#: The longest readable label of a swept string; a longer one is hashed.
LABEL_LENGTH = 40


def _format_value(value: Any, key_version: int = KEY_VERSION) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return f"{value:g}"
    if isinstance(value, str) and re.match(r"^[\w.+-]+$", value):
        return value
    if isinstance(value, str):  # 'folder:/data/x' -> 'folder-data-x' (readable and safe)
        slug = re.sub(r"[^\w.+-]+", "-", value).strip("-")
        if 0 < len(slug) <= LABEL_LENGTH:
            return slug
    if isinstance(value, list) and not value:
        return "none"
    if isinstance(value, list) and all(isinstance(v, dict) and "name" in v for v in value):
        return "+".join(_component_slug(v, key_version) for v in value)
    return variant_label(value, key_version)


def _component_slug(component: dict[str, Any], key_version: int) -> str:
    params = component.get("params", {})
    values = "-".join(_format_value(v, key_version) for v in params.values()
                      if isinstance(v, int | float | str))
    return f"{component['name']}{values}"


# --- components --------------------------------------------------------------------------

def _resolve(document: ScenarioDocument, check: ComponentChecker, seeds: int
             ) -> tuple[ConditionSpec, list[str]]:
    """A condition's components, each one's params validated by its plugin, and warnings
    about what runs but may not be meant (a test too short to show its whole set)."""
    registry = check.registry
    check.problems = []
    warnings: list[str] = []

    def configured(kind: ComponentKind, location: str, config: ComponentConfig,
                   runs: int = seeds) -> Configured | None:
        params = check.params(kind, location, config.name, config.params, runs)
        return None if params is None else Configured(config.name, params)

    textures = {}
    for role in ("train", "test"):
        texture = check.texture_set(f"textures.{role}", getattr(document.textures, role))
        if texture is not None:
            textures[role] = texture[0]
            if role == "test":
                warnings.extend(_coverage_warning(document.protocol.test, *texture))
    backend = configured("backend", "backend", document.backend)
    perturbations = []
    for index, insult in enumerate(document.perturbations):
        location = f"perturbations.{index}"
        schedule = InsultSchedule.of(insult)
        ramp_problems = schedules.ramp_problems(registry, insult, location)
        check.problems += ramp_problems
        found = None if ramp_problems else configured(
            "perturbation", location, schedules.with_ramp_end(insult))
        if found is not None:
            perturbations.append(PerturbationChoice(found.name, found.params, schedule))
        check.problems += schedules.timing_problems(schedule, document.protocol.train,
                                                    location)
    controllers = []
    for index, controller in enumerate(document.controllers):
        found = configured("controller", f"controllers.{index}", controller,
                           controller.seeds or seeds)
        if found is not None:
            controllers.append(ControllerChoice(found.name, found.params,
                                                controller.display_label, controller.seeds))
    if check.problems or backend is None:
        raise _Problems(check.problems)
    return ConditionSpec(backend, TextureChoices(textures["train"], textures["test"]),
                         document.protocol, tuple(perturbations), tuple(controllers)), warnings


def _coverage_warning(test: EvalConfig, choice: TextureSetChoice, count: int) -> list[str]:
    """A warning when the test draws fewer textures than its set holds."""
    if not test.enabled or test.texture_draws >= count:
        return []
    return [f"protocol.test: {test.iterations} iterations with a new texture every "
            f"{test.texture_period} show {test.texture_draws} of the {count} textures of "
            f"'{choice.reference}' (make protocol.test.iterations at least "
            f"{count * test.texture_period} to show them all)"]


def _component_problems(raw: dict[str, Any], registry: Registry) -> list[str]:
    """Best-effort plugin checks of a document whose core schema did not validate (the
    same checks as a valid one's, of what can be read)."""
    entries: list[tuple[ComponentKind, str, Any]] = [("backend", "backend", raw.get("backend"))]
    sections: tuple[tuple[ComponentKind, str], ...] = (("perturbation", "perturbations"),
                                              ("controller", "controllers"))
    for kind, section in sections:
        items = raw.get(section)
        if isinstance(items, list):
            entries += [(kind, f"{section}.{i}", item) for i, item in enumerate(items)]
    check = ComponentChecker(registry)
    for kind, location, entry in entries:
        if isinstance(entry, dict) and isinstance(entry.get("name"), str):
            params = entry.get("params", {})
            check.params(kind, location, entry["name"], params if isinstance(params, dict)
                         else {})
    textures = raw.get("textures")
    if isinstance(textures, dict):
        for role in ("train", "test"):
            reference = textures.get(role)
            if isinstance(reference, str | dict):
                check.texture_set(f"textures.{role}", reference)
    return check.problems


def _dedupe(lines: list[str]) -> list[str]:
    return list(dict.fromkeys(lines))
