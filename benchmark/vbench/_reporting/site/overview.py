"""The overview's answer to "which controller is best at what": entries per condition
(an insult on a backend), ranked by the greedy test median, and the controllers x
insults grid behind the heat map and the aggregates.

Every scenario enters it but the ablations and variants (:data:`OWN_PAGE_ONLY`), which
have their own pages. Where several scenarios have the same controller under the same
insult, the entry is the one with the most seeds (then a trained one, then the scenario
earlier in :data:`PREFERRED`, then by name).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from vbench._engine import metrics_catalog as catalog
from vbench._engine.metrics import Estimate
from vbench._reporting.grouping import natural_key
from vbench._reporting.site.paper import STUDY_SCENARIOS, PaperValue, paper_values
from vbench._reporting.site.records import RowRecord, ScenarioRecord

HEADLINE_METRIC = catalog.SITE_KEY[0].name
PREFERRED = ("control", "random_baseline", "pan_sweep", "blur_sweep", "roll_sweep",
             "tilt_sweep", "classic_blur", "classic_roll", "classic_tilt", "classic_pan",
             "backends", "backends_trained", "ppo")
#: Shipped scenarios that vary the AEC or the protocol rather than compare controllers
#: (the study's random walk probes learned bases: its test scores no controller's vergence).
OWN_PAGE_ONLY = frozenset({"aec_rates", "control_starts_0_10", "textured_pan_sweep",
                           "adaptation", "control_under_insults", "smoke",
                           "aec_sensitivity_random_walk"}) | STUDY_SCENARIOS
#: How the insults are ordered: clean first, then the paper's order.
INSULT_ORDER = ("clean", "pan", "blur", "roll", "tilt")


@dataclass(frozen=True)
class Entry:
    """A controller under a condition, from one scenario's row."""

    scenario: str
    row: RowRecord
    score: Estimate
    paper: tuple[PaperValue, ...]

    @property
    def controller(self) -> str:
        return self.row.controller

    @property
    def condition(self) -> RankedCondition:
        return RankedCondition(self.row.insult, self.row.backend)


@dataclass(frozen=True, order=True)
class RankedCondition:
    """An insult on a backend: what the overview ranks controllers under."""

    insult: str
    backend: str

    @property
    def title(self) -> str:
        return self.insult if self.backend == "planar" else f"{self.insult} ({self.backend})"

    def sort_key(self) -> tuple[object, ...]:
        kind = re.split(r"[ +]", self.insult)[0]
        rank = INSULT_ORDER.index(kind) if kind in INSULT_ORDER else len(INSULT_ORDER)
        return (self.backend != "planar", self.backend, rank, natural_key(self.insult))


def _preference(entry: Entry) -> tuple[object, ...]:
    order = (PREFERRED.index(entry.scenario) if entry.scenario in PREFERRED
             else len(PREFERRED))
    return (-entry.score.count, not entry.row.trained, order, entry.scenario)


def entries(records: Sequence[ScenarioRecord]) -> list[Entry]:
    """One entry per (controller, condition) of the compared scenarios."""
    best: dict[tuple[str, RankedCondition], Entry] = {}
    for record in records:
        if record.scenario in OWN_PAGE_ONLY:
            continue
        for row in record.rows:
            score = row.value(HEADLINE_METRIC)
            if score is None or "[" in row.condition:  # a variant run with --set
                continue
            entry = Entry(record.scenario, row, score,
                          paper_values(record.scenario, row.plugin, row.insult, row.backend,
                                       row.trained))
            key = (row.controller, entry.condition)
            if key not in best or _preference(entry) < _preference(best[key]):
                best[key] = entry
    return list(best.values())


def by_condition(found: Sequence[Entry]) -> list[tuple[RankedCondition, list[Entry]]]:
    """Conditions in order, each with its entries ranked (lowest error first)."""
    groups: dict[RankedCondition, list[Entry]] = {}
    for entry in found:
        groups.setdefault(entry.condition, []).append(entry)
    return [(condition, sorted(groups[condition], key=lambda e: (e.score.mean, e.controller)))
            for condition in sorted(groups, key=RankedCondition.sort_key)]


@dataclass(frozen=True)
class Grid:
    """Controllers x conditions on the planar backend (the heat map)."""

    controllers: tuple[str, ...]
    conditions: tuple[RankedCondition, ...]
    cells: dict[tuple[str, RankedCondition], Entry]

    def common(self, controllers: Sequence[str]) -> list[RankedCondition]:
        """The conditions every one of ``controllers`` ran under."""
        return [c for c in self.conditions
                if all((name, c) in self.cells for name in controllers)]


def grid(found: Sequence[Entry]) -> Grid:
    """The heat map's grid: planar conditions, and the controllers seen under at least
    two of them (ablations seen only on the clean scene stay on their pages)."""
    planar = [e for e in found if e.row.backend == "planar"]
    conditions = sorted({e.condition for e in planar}, key=RankedCondition.sort_key)
    seen: dict[str, set[RankedCondition]] = {}
    for entry in planar:
        seen.setdefault(entry.controller, set()).add(entry.condition)
    controllers = sorted((name for name, where in seen.items() if len(where) >= 2),
                         key=lambda name: (-len(seen[name]), name))
    cells = {(e.controller, e.condition): e for e in planar if e.controller in controllers}
    return Grid(tuple(controllers), tuple(conditions), cells)
