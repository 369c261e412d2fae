"""Results -> leaderboard tables: per scenario, condition and controller, over seeds.

Each cell is a mean over seeds with a percentile-bootstrap 95% confidence interval
(resampling seeds; a fixed generator, so tables are reproducible). Every row records
how many seeds it pools and the versions and git revisions they ran with.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from vbench._engine import metrics_catalog as catalog
from vbench._engine.metrics import LEARNED_PREFIX, Estimate, bootstrap_mean, training_curve
from vbench._engine.results import ResultStore, RunRow
from vbench._reporting.grouping import group_runs, natural_key

#: Training iterations at which the AME curve is reported (if the run is that long).
CHECKPOINTS = catalog.CHECKPOINTS
#: Recovery after an insult's onset or offset mid-training (vbench._engine.recovery_metrics); only
#: scenarios with such a schedule have them, so other tables keep their columns.
RECOVERY_COLUMNS = catalog.names(catalog.RECOVERY)
#: Columns a seed may lack by what it did (a seed that never recovered has no recovery
#: time): they do not count against how many seeds a row pools.
SOMETIMES_MISSING = frozenset(catalog.names(catalog.SOMETIMES_MISSING))
COLUMNS = catalog.names(catalog.LEADERBOARD)


@dataclass
class Row:
    """One leaderboard row: a (scenario, condition, controller) over its seeds."""

    scenario: str
    condition: str
    controller: str
    backend: str
    seeds: list[int]
    cells: dict[str, Estimate] = field(default_factory=dict)
    learned: dict[str, Estimate] = field(default_factory=dict)
    versions: set[str] = field(default_factory=set)
    revisions: set[str] = field(default_factory=set)


def checkpoint_values(store: ResultStore, run: RunRow) -> dict[str, float]:
    """The AME curve of a run at the checkpoints its length reaches."""
    if not run.trained:
        return {}
    train = run.protocol.train
    period = train.stimulus_period
    curve = training_curve(store.series(run.id, "train/error"), period, train.ame_window)
    values = {}
    for iteration in CHECKPOINTS:
        if iteration < train.iterations:  # the end is ame_final
            values[catalog.checkpoint(iteration).name] = float(curve[iteration // period - 1])
    return values


def build_rows(store: ResultStore, scenarios: Iterable[str] | None = None) -> list[Row]:
    """Aggregate the finished runs of the given scenarios (all if None)."""
    wanted = set(scenarios) if scenarios else None
    return rows_of([run for run in store.runs(status="finished")
                    if wanted is None or run.scenario in wanted],
                   lambda run: checkpoint_values(store, run))


def rows_of(finished: Iterable[RunRow],
            checkpoints: Callable[[RunRow], dict[str, float]]) -> list[Row]:
    """Aggregate finished runs; ``checkpoints`` gives a run's AME at the checkpoints (a
    submitted run holds them among its metrics)."""
    rows = []
    for scenario, condition, controller, runs in group_runs(finished):
        row = Row(scenario, condition, controller, runs[0].backend,
                  sorted(r.seed_index for r in runs))
        per_run = [dict(r.metrics, **checkpoints(r)) for r in runs]
        for name in (*[catalog.checkpoint(c).name for c in CHECKPOINTS], *COLUMNS):
            row.cells[name] = bootstrap_mean([m.get(name, float("nan")) for m in per_run])
        for name in {key for m in per_run for key in m if key.startswith(LEARNED_PREFIX)}:
            row.learned[name.removeprefix(LEARNED_PREFIX)] = bootstrap_mean(
                [m.get(name, float("nan")) for m in per_run])
        for run in runs:
            row.versions.add(", ".join(f"{k} {v}" for k, v in sorted(run.versions.items())
                                       if k in ("python", "numpy")) or "?")
            row.revisions.add(run.git_revision or "unknown")
        rows.append(row)
    return rows


def table_columns(rows: Sequence[Row]) -> list[str]:
    """The metric columns that at least one row has a value for."""
    names = [catalog.checkpoint(c).name for c in CHECKPOINTS] + list(COLUMNS)
    return [n for n in names if any(row.cells[n].count for row in rows)]


def learned_columns(rows: Sequence[Row]) -> list[str]:
    """The controllers' summary names (``learned/`` dropped) that some row has."""
    return sorted({name for row in rows for name in row.learned}, key=natural_key)


def _learned_cells(row: Row, columns: Sequence[str]) -> list[str]:
    return [row.learned[c].format() if c in row.learned else "-" for c in columns]


def _learned_markdown(rows: Sequence[Row]) -> list[str]:
    columns = learned_columns(rows)
    if not columns:
        return []
    lines = ["What the controllers learned (their `summary()`, taken at the end of each run; "
             "mean over seeds [95% bootstrap CI]):", "",
             "| condition | controller | " + " | ".join(columns) + " |",
             "|---|---|" + "---|" * len(columns)]
    lines += [f"| {row.condition} | {row.controller} | "
              + " | ".join(_learned_cells(row, columns)) + " |" for row in rows if row.learned]
    return [*lines, ""]


def _caption(columns: Sequence[str]) -> str:
    """What the shown columns mean (only those shown)."""
    notes = ["Mean over seeds [95% bootstrap CI], degrees."]
    if any(c.startswith("ame_") for c in columns):
        notes.append("`ame_final`: the last value of the AME curve (eq. 8);")
    if any(c.startswith("tail_") for c in columns):
        notes.append("`tail_*`: the last 1,000 training stimuli;")
    if any(c.startswith("test_") for c in columns):
        notes.append("`test_*`: the greedy test on held-out textures;")
    if any(c in RECOVERY_COLUMNS for c in columns):
        notes.append("`pre_*`: the training error over the 1,000 stimuli before an insult's "
                     "onset (offset), `peak_after_*`: the highest mean over 50 stimuli after "
                     "it, `recovery_*`: stimuli until such a mean is back within 1.5x the "
                     "level before, counted from where the insult stops changing (a step's "
                     "onset, a ramp's end; a seed that never recovered is left out), "
                     "`recovered*`: the share of seeds that did;")
    return " ".join(notes).removesuffix(";") + ("." if len(notes) > 1 else "")


def markdown(rows: Sequence[Row], title: str) -> str:
    columns = table_columns(rows)
    lines = [f"## {title}", "", _caption(columns), "",
             "| condition | controller | seeds | " + " | ".join(columns) + " |",
             "|---|---|---|" + "---|" * len(columns)]
    for row in rows:
        cells = " | ".join(row.cells[c].format() for c in columns)
        pooled = min((row.cells[c].count for c in columns if c not in SOMETIMES_MISSING),
                     default=len(row.seeds))
        seeds = str(len(row.seeds)) if pooled == len(row.seeds) else f"{pooled} of {len(row.seeds)}"
        lines.append(f"| {row.condition} | {row.controller} | {seeds} | {cells} |")
    lines.append("")
    lines += _learned_markdown(rows)
    revisions = sorted({r for row in rows for r in row.revisions})
    lines += [f"Backends: {', '.join(sorted({row.backend for row in rows}))}. "
              f"Git revisions: {', '.join(revisions)}.", ""]
    return "\n".join(lines)


def csv_text(rows: Sequence[Row]) -> str:
    columns = table_columns(rows)
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    header = ["scenario", "condition", "controller", "backend", "seeds"]
    learned = learned_columns(rows)
    for name in (*columns, *(f"{LEARNED_PREFIX}{n}" for n in learned)):
        header += [name, f"{name}_low", f"{name}_high"]
    writer.writerow(header)
    missing = Estimate(float("nan"), float("nan"), float("nan"), 0)
    for row in rows:
        line: list[object] = [row.scenario, row.condition, row.controller, row.backend,
                              len(row.seeds)]
        cells = [row.cells[name] for name in columns]
        cells += [row.learned.get(name, missing) for name in learned]
        for cell in cells:
            line += [f"{cell.mean:.6g}", f"{cell.low:.6g}", f"{cell.high:.6g}"]
        writer.writerow(line)
    return buffer.getvalue()

