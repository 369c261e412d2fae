"""One line per shipped scenario: its name, what it runs, its jobs and estimated cost."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from vbench._engine.jobs import JobSpec
from vbench._engine.scenario import load_scenario, read_toml
from vbench._engine.suite import scenario_files
from vbench._host.plugins import Registry
from vbench._shipping import catalog
from vbench._shipping.estimates import Rates, estimate
from vbench.errors import ScenarioError


@dataclass(frozen=True)
class ShippedScenario:
    """A shipped scenario or suite, as ``vbench scenarios`` lists it."""

    name: str
    kind: str  # "scenario" or "suite"
    description: str
    path: str
    jobs: int | None  # None: it does not load here (the problem says why)
    core_hours: float | None
    problem: str | None = None
    members: tuple[str, ...] = ()


def _any_start_file(path: Path) -> bool:
    return True  # listing: start files that an earlier run would store are not checked


def _jobs(path: Path, registry: Registry) -> list[JobSpec]:
    return load_scenario(path, registry, (), _any_start_file).jobs()


def summarize(name: str, registry: Registry, rates: Rates) -> ShippedScenario:
    """The listing line of the shipped scenario ``name``."""
    path = catalog.shipped_path(name)
    if path is None:
        raise ScenarioError(f"{name}: no shipped scenario of that name")
    raw = read_toml(path)
    suite = "suite" in raw
    header = raw.get("suite" if suite else "scenario", {})
    description = str(header.get("description", "")) if isinstance(header, dict) else ""
    members: tuple[str, ...] = ()
    try:
        files = scenario_files([path]) if suite else [path]
        members = tuple(file.stem for file in files) if suite else ()
        jobs = [job for file in files for job in _jobs(file, registry)]
    except ScenarioError as exc:
        first = str(exc).splitlines()[0]
        return ShippedScenario(name, "suite" if suite else "scenario", description, str(path),
                               None, None, first, members)
    cost = estimate(jobs, rates)
    problem = (f"no measured rate for {', '.join(cost.unknown)} (not counted)"
               if cost.unknown else None)
    return ShippedScenario(name, "suite" if suite else "scenario", description, str(path),
                           len(jobs), cost.core_hours, problem, members)


def summarize_all(registry: Registry, rates: Rates) -> list[ShippedScenario]:
    """Every shipped scenario and suite, by name."""
    return [summarize(name, registry, rates) for name in catalog.shipped_names()]
