"""Part of a scenario's jobs: some conditions, some controllers (``vbench run --condition``).

A study too long for one sitting runs in parts that ask the most first (one insult, then
the next); the jobs keep the keys of the whole scenario, so the parts add up to it and a
run of the whole afterwards skips what they finished.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from vbench._engine.jobs import JobSpec
from vbench._engine.scenario import Scenario
from vbench.errors import ScenarioError


@dataclass(frozen=True)
class JobSelection:
    """Condition ids and controller labels to run; an empty set picks every one."""

    conditions: frozenset[str] = frozenset()
    controllers: frozenset[str] = frozenset()

    @property
    def everything(self) -> bool:
        return not self.conditions and not self.controllers

    def jobs_of(self, scenario: Scenario, key_version: int) -> list[JobSpec]:
        """The picked jobs of ``scenario`` keyed at ``key_version``, in its order."""
        return scenario.jobs(key_version, conditions=self.conditions, labels=self.controllers)

    def check_against(self, scenarios: Sequence[Scenario]) -> None:
        """Fail, naming the id and what there is, when a condition or controller asked for
        is in none of ``scenarios`` (a typo would otherwise run nothing, silently)."""
        conditions = {condition.id for scenario in scenarios
                      for condition in scenario.conditions}
        labels = {label for scenario in scenarios for label in scenario.labels()}
        for option, asked, present in (("--condition", self.conditions, conditions),
                                       ("--controller", self.controllers, labels)):
            missing = sorted(asked - present)
            if missing:
                names = ", ".join(repr(name) for name in missing)
                raise ScenarioError(f"{option} {names}: in none of the scenarios "
                                    f"(they have: {', '.join(sorted(present))})")
