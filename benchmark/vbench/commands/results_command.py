"""``vbench results``: one row per stored run, as a table, JSON or CSV."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import click
from rich.console import Console
from rich.table import Table

from vbench.commands.options import db_option
from vbench.errors import VbenchError
from vbench.leaderboard import COLUMNS as METRIC_COLUMNS
from vbench.results import ResultStore, RunRow

COLUMNS = ("id", "scenario", "condition", "controller", "backend", "seed", "status")
METRICS = METRIC_COLUMNS[:6]


def row_dict(run: RunRow, metric_names: tuple[str, ...] = METRICS) -> dict[str, Any]:
    row: dict[str, Any] = {"id": run.id, "scenario": run.scenario, "condition": run.condition,
                           "controller": run.controller, "backend": run.backend,
                           "seed": run.seed_index, "status": run.status}
    for name in metric_names:
        row[name] = run.metrics.get(name)
    return row


@click.command()
@db_option
@click.option("--format", "output", type=click.Choice(["table", "json", "csv"]),
              default="table", show_default=True)
@click.option("--scenario", default=None, help="Only this scenario.")
@click.option("--status", type=click.Choice(["finished", "failed"]), default=None)
def results(db: str, output: str, scenario: str | None, status: str | None) -> int:
    """Print one row per stored run (metrics such as ame_final and test_median)."""
    if not Path(db).exists():
        raise VbenchError(f"{db}: no results database (run a scenario first, or pass --db)")
    with ResultStore(db) as store:
        runs = store.runs(scenario=scenario, status=status)
    if output == "json":
        rows = [dict(row_dict(run), metrics=run.metrics, error=run.error,
                     git_revision=run.git_revision, versions=run.versions,
                     duration_s=run.duration_s, finished_at=run.finished_at) for run in runs]
        click.echo(json.dumps(rows, indent=2))
    elif output == "csv":
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=[*COLUMNS, *METRICS, "error"])
        writer.writeheader()
        for run in runs:
            writer.writerow(dict(row_dict(run), error=run.error or ""))
        click.echo(buffer.getvalue(), nl=False)
    else:
        _print_table(runs)
    return 0


def _print_table(runs: list[RunRow]) -> None:
    table = Table(title=f"{len(runs)} run(s)")
    for column in (*COLUMNS, *METRICS):
        table.add_column(column, justify="right" if column in METRICS else "left")
    for run in runs:
        row = row_dict(run)
        cells = [str(row[c]) for c in COLUMNS]
        cells += ["" if row[m] is None else f"{row[m]:.3f}" for m in METRICS]
        table.add_row(*cells)
    Console(width=200).print(table)
