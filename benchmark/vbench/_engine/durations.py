"""What runs cost: core-seconds per scenario and controller, from the stored durations.

Each job runs on one CPU, so a run's wall-clock duration is the core-seconds it used.
The sum over a scenario is what it costs; divided by N CPUs it bounds the wall clock of
that scenario on N CPUs from below (jobs do not pack perfectly, and no job splits).
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass

from vbench._engine.results import RunRow


@dataclass(frozen=True)
class Cost:
    """The finished runs of one controller in one scenario, and the time they took."""

    scenario: str
    controller: str
    runs: int
    median_s: float
    total_s: float
    longest_s: float

    @property
    def typical_s(self) -> float:
        """The median run times the number of runs: ignores a run slowed by a pause."""
        return self.median_s * self.runs


def costs(runs: Iterable[RunRow]) -> list[Cost]:
    """One :class:`Cost` per scenario and controller, in order of scenario then label."""
    durations: dict[tuple[str, str], list[float]] = defaultdict(list)
    for run in runs:
        if run.status == "finished" and run.duration_s is not None:
            durations[run.scenario, run.controller].append(run.duration_s)
    return [Cost(scenario, controller, len(seconds), statistics.median(seconds),
                 sum(seconds), max(seconds))
            for (scenario, controller), seconds in sorted(durations.items())]


def wall_clock_bound_s(items: Iterable[Cost], cpus: int) -> float:
    """The least wall-clock time these runs could take on ``cpus`` CPUs."""
    if cpus < 1:
        raise ValueError(f"cpus must be at least 1, not {cpus}")
    listed = list(items)
    if not listed:
        return 0.0
    return max(sum(c.total_s for c in listed) / cpus, max(c.longest_s for c in listed))
