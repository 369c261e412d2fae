"""Runs grouped into configurations: the seeds of one condition and controller pool."""

from __future__ import annotations

import re
from collections.abc import Iterable

from vbench._engine.jobs import digest
from vbench._engine.results import RunRow


def natural_key(text: str) -> list[object]:
    """Sort 'blur4' before 'blur16': digit runs compare as numbers."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", text)]


def variant(run: RunRow) -> str:
    """A hash of a run's config but for its seed: runs pool only if it matches."""
    return digest(run.config.without_seed())[:8]


def group_runs(runs: Iterable[RunRow]) -> list[tuple[str, str, str, list[RunRow]]]:
    """(scenario, condition label, controller, runs): the seeds of one configuration each.

    Runs of one condition and controller that differ otherwise (e.g. by ``--set``) are
    kept apart, their condition labelled ``condition [variant]``.
    """
    groups: dict[tuple[str, str, str, str], list[RunRow]] = {}
    for run in runs:
        groups.setdefault((run.scenario, run.condition, run.controller, variant(run)),
                          []).append(run)
    labels = [key[:3] for key in groups]
    out = []
    for (scenario, condition, controller, config), members in sorted(
            groups.items(), key=lambda item: (item[0][0], natural_key(item[0][1]))):
        if labels.count((scenario, condition, controller)) > 1:
            condition = f"{condition} [{config}]"
        out.append((scenario, condition, controller, members))
    return out
