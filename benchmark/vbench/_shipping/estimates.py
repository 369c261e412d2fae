"""What a scenario will cost before it runs: core-hours from seconds per iteration.

The same data as ``vbench results --cost`` (each finished run's duration, one CPU per
run), turned into a rate: a run's duration over its iterations, the median per controller
plugin and backend. A job is estimated as its iterations times the rate of its controller
on its backend. Rates come from the user's own runs where there are any, else from
``cost_reference.json``: rates fitted the same way from runs on vbench's 2-core
development machine (regenerate it with :func:`fit_rates` over a results database).
"""

from __future__ import annotations

import json
import statistics
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from vbench._engine.jobs import JobSpec
from vbench._engine.results import RunRow

REFERENCE = Path(__file__).resolve().parent / "cost_reference.json"


@dataclass(frozen=True)
class Rates:
    """Seconds per iteration by (controller plugin, backend), and where they came from."""

    by_pair: dict[tuple[str, str], float]
    source: str
    fallback_s: float = field(default=0.0)

    def rate(self, controller: str, backend: str) -> float | None:
        """The pair's rate; else the controller's on any backend (the slowest); else None."""
        if (controller, backend) in self.by_pair:
            return self.by_pair[controller, backend]
        same = [rate for (name, _), rate in self.by_pair.items() if name == controller]
        return max(same) if same else None

    def merged_over(self, base: Rates) -> Rates:
        """These rates, with ``base``'s for the pairs these lack."""
        return Rates({**base.by_pair, **self.by_pair}, f"{self.source}, else {base.source}")


def _iterations(run: RunRow) -> int:
    protocol = run.protocol
    return ((protocol.train.iterations if protocol.train.enabled else 0)
            + (protocol.test.iterations if protocol.test.enabled else 0))


def fit_rates(runs: Iterable[RunRow], source: str) -> Rates:
    """The median seconds per iteration of the finished runs, per controller and backend."""
    samples: dict[tuple[str, str], list[float]] = defaultdict(list)
    for run in runs:
        iterations = _iterations(run)
        if run.status == "finished" and run.duration_s is not None and iterations > 0:
            samples[run.config.controller.name, run.backend].append(
                run.duration_s / iterations)
    return Rates({pair: statistics.median(values) for pair, values in samples.items()}, source)


def reference_rates(path: Path = REFERENCE) -> Rates:
    """The rates shipped with vbench."""
    data = json.loads(path.read_text(encoding="utf-8"))
    pairs = {(item["controller"], item["backend"]): float(item["seconds_per_iteration"])
             for item in data["rates"]}
    return Rates(pairs, data["source"])


@dataclass(frozen=True)
class Estimate:
    """A scenario's estimated cost; ``unknown`` lists pairs without a rate."""

    core_hours: float
    unknown: tuple[str, ...]


def estimate(jobs: Iterable[JobSpec], rates: Rates) -> Estimate:
    """The core-hours of ``jobs`` at ``rates`` (pairs without a rate count zero)."""
    seconds = 0.0
    unknown: set[str] = set()
    for job in jobs:
        rate = rates.rate(job.controller.name, job.backend.name)
        if rate is None:
            unknown.add(f"{job.controller.name} on {job.backend.name}")
            continue
        seconds += rate * job.iterations
    return Estimate(seconds / 3600, tuple(sorted(unknown)))
