"""Several scenarios run by one command: files named on the command line, or listed by a
suite file (a TOML file with a ``[suite]`` table), in order.

A later scenario may start from what an earlier one stores (the adaptation experiment
starts from the control's learned states): a start file that lies in the artifacts
folder of an earlier scenario of the same command is checked when its turn comes, not
before, so the whole paper runs from one command.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from pydantic import Field, ValidationError

from vbench._engine.scenario import Scenario, load_scenario, read_toml
from vbench._engine.schema import StrictModel
from vbench._host.plugins import Registry
from vbench._host.validation import describe_errors
from vbench._shipping import catalog
from vbench.errors import ScenarioError


class SuiteHeader(StrictModel):
    """``[suite]``: scenario files, relative to the suite file, or shipped scenarios by
    name, run in this order."""

    description: str = ""
    scenarios: list[str] = Field(min_length=1, description="scenario files or shipped "
                                                           "names, in order")


class SuiteDocument(StrictModel):
    suite: SuiteHeader


@dataclass(frozen=True)
class PlannedScenario:
    """A scenario of the command, with what it will be loaded from when its turn comes."""

    path: Path
    scenario: Scenario
    deferred: bool  # some start file comes from an earlier scenario: load again then


def scenario_files(arguments: Sequence[str | Path]) -> list[Path]:
    """The scenario files the arguments name (paths, or shipped names), suite files
    expanded (in order, once each)."""
    out: list[Path] = []
    for argument in arguments:
        for path in _expand(catalog.locate(argument).path, ()):
            if path.resolve() not in {p.resolve() for p in out}:
                out.append(path)
    return out


def _expand(path: Path, seen: tuple[Path, ...]) -> list[Path]:
    raw = read_toml(path)
    if "suite" not in raw:
        return [path]
    if path.resolve() in seen:
        raise ScenarioError(f"{path}: a suite that includes itself")
    try:
        suite = SuiteDocument.model_validate(raw)
    except ValidationError as exc:
        lines = describe_errors(exc, SuiteDocument)
        raise ScenarioError("\n".join(f"{path}: {line}" for line in lines)) from None
    files = []
    for name in suite.suite.scenarios:
        files += _expand(catalog.member(path, name), (*seen, path.resolve()))
    return files


def plan(files: Sequence[Path], registry: Registry, overrides: Sequence[str],
         artifacts: Path) -> list[PlannedScenario]:
    """Load every scenario up front (every error reported before anything runs); a start
    file under ``artifacts/<an earlier scenario>/`` may be missing yet."""
    planned: list[PlannedScenario] = []
    problems: list[str] = []
    for path in files:
        earlier = [artifacts.resolve() / item.scenario.name for item in planned]
        deferred: list[Path] = []

        def produced(candidate: Path, earlier: list[Path] = earlier,
                     deferred: list[Path] = deferred) -> bool:
            if any(candidate.resolve().is_relative_to(folder) for folder in earlier):
                deferred.append(candidate)
                return True
            return False

        try:
            scenario = load_scenario(path, registry, overrides, produced)
        except ScenarioError as exc:
            problems.append(str(exc))
            continue
        planned.append(PlannedScenario(path, scenario, bool(deferred)))
    if problems:
        raise ScenarioError("\n".join(problems))
    names = [item.scenario.name for item in planned]
    twice = sorted({name for name in names if names.count(name) > 1})
    if twice:
        raise ScenarioError(f"two files define the scenario {', '.join(twice)}: name them "
                            f"apart")
    return planned


def ready(item: PlannedScenario, registry: Registry, overrides: Sequence[str]) -> Scenario:
    """The scenario to run now: loaded again if it waited for an earlier one's files."""
    if not item.deferred:
        return item.scenario
    return load_scenario(item.path, registry, overrides)


def batches(planned: Sequence[PlannedScenario]) -> list[list[PlannedScenario]]:
    """Consecutive scenarios that can run together, in one executor: a scenario that
    starts from an earlier one's files waits for everything before it."""
    out: list[list[PlannedScenario]] = []
    for item in planned:
        if not out or item.deferred:
            out.append([])
        out[-1].append(item)
    return out
