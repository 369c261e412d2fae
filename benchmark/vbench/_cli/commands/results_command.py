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

from vbench._cli.commands.options import db_option
from vbench._engine.durations import Cost, costs, wall_clock_bound_s
from vbench._engine.metrics_catalog import RESULTS_TABLE, names
from vbench._engine.results import ResultStore, RunRow
from vbench.errors import VbenchError

COLUMNS = ("id", "scenario", "condition", "controller", "backend", "seed", "status")
METRICS = names(RESULTS_TABLE)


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
@click.option("--show", "show", default=None, metavar="RUN",
              help="Print one run in full (configuration, metrics, versions, the traceback of "
                   "a failure): its id or job key (a prefix of 6 or more characters).")
@click.option("--cost", "cost", is_flag=True,
              help="Instead of the runs, what they cost: core-hours per scenario and "
                   "controller, and the least wall clock on --cpus CPUs.")
@click.option("--cpus", type=click.IntRange(min=1), default=2, show_default=True,
              help="The CPUs --cost bounds the wall clock for.")
def results(db: str, output: str, scenario: str | None, status: str | None,
            show: str | None, cost: bool, cpus: int) -> int:
    """Print one row per stored run (metrics such as ame_final and test_median)."""
    if not Path(db).exists():
        raise VbenchError(f"{db}: no results database (run a scenario first, or pass --db)")
    with ResultStore(db) as store:
        if show is not None:
            _show(store.find(show))
            return 0
        runs = store.runs(scenario=scenario, status=status)
        if scenario is not None and not runs and scenario not in store.scenarios():
            known = ", ".join(store.scenarios()) or "none"
            raise VbenchError(f"{db}: no scenario named {scenario!r} (scenarios there: "
                              f"{known})")
    if cost:
        _print_costs(costs(runs), output, cpus)
    elif output == "json":
        rows = [dict(row_dict(run), metrics=run.metrics, error=run.error,
                     git_revision=run.git_revision, versions=run.versions,
                     duration_s=run.duration_s, finished_at=run.finished_at) for run in runs]
        click.echo(json.dumps(rows, indent=2))
    elif output == "csv":
        _echo_csv([dict(row_dict(run), error=run.error or "") for run in runs],
                  (*COLUMNS, *METRICS, "error"))
    else:
        _print_table(runs)
    return 0


def _echo_csv(rows: list[dict[str, Any]], names: tuple[str, ...]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=names)
    writer.writeheader()
    writer.writerows(rows)
    click.echo(buffer.getvalue(), nl=False)


def _print_table(runs: list[RunRow]) -> None:
    table = Table(title=f"{len(runs)} run(s)")
    errors = any(run.error for run in runs)
    for column in (*COLUMNS, *METRICS, *(("error",) if errors else ())):
        table.add_column(column, justify="right" if column in METRICS else "left")
    for run in runs:
        row = row_dict(run)
        cells = [str(row[c]) for c in COLUMNS]
        cells += ["" if row[m] is None else f"{row[m]:.3f}" for m in METRICS]
        if errors:
            first = (run.error or "").splitlines()[0] if run.error else ""
            cells.append(first if len(first) <= 70 else first[:67] + "...")
        table.add_row(*cells)
    Console(width=240).print(table)
    if errors:
        Console(stderr=True).print("the whole error of a run: vbench results --show ID",
                                   highlight=False)


def _print_costs(items: list[Cost], output: str, cpus: int) -> None:
    names = ("scenario", "controller", "runs", "median_s", "total_s", "longest_s")
    rows = [{name: getattr(item, name) for name in names} for item in items]
    if output == "json":
        click.echo(json.dumps(rows, indent=2))
        return
    if output == "csv":
        _echo_csv(rows, names)
        return
    table = Table(title="finished runs: what they cost (one CPU per run)")
    for column in ("scenario", "controller", "runs", "median s", "longest s", "core-hours",
                   "typical core-hours"):
        table.add_column(column, justify="left" if column in ("scenario", "controller")
                         else "right")
    for item in items:
        table.add_row(item.scenario, item.controller, str(item.runs), f"{item.median_s:.1f}",
                      f"{item.longest_s:.1f}", f"{item.total_s / 3600:.2f}",
                      f"{item.typical_s / 3600:.2f}")
    total = sum(item.total_s for item in items)
    typical = sum(item.typical_s for item in items)
    table.add_row("all", "", str(sum(item.runs for item in items)), "", "",
                  f"{total / 3600:.2f}", f"{typical / 3600:.2f}", end_section=True)
    console = Console(width=240)
    console.print(table)
    console.print(f"on {cpus} CPU(s): at least {wall_clock_bound_s(items, cpus) / 3600:.2f} h "
                  "of wall clock (typical core-hours: the median run times the runs, "
                  "blind to a run slowed by a pause)", highlight=False)


def _show(run: RunRow) -> None:
    """One run in full, as plain text."""
    lines = [f"run {run.id}: {run.scenario} / {run.condition} / {run.controller} / seed "
             f"{run.seed_index}: {run.status}",
             f"job key {run.job_key}; backend {run.backend}; git revision "
             f"{run.git_revision or 'unknown'}; ended {run.finished_at or '?'}"
             + (f" after {run.duration_s:.1f} s" if run.duration_s is not None else ""),
             "", "configuration:", json.dumps(run.config.form(), indent=2, sort_keys=True)]
    if run.metrics:
        lines += ["", "metrics:"] + [f"  {name} = {value:.6g}" for name, value in
                                     sorted(run.metrics.items())]
    if run.versions:
        lines += ["", "versions: " + ", ".join(f"{k} {v}" for k, v in
                                              sorted(run.versions.items()))]
    if run.error:
        lines += ["", f"error: {run.error}"]
    if run.traceback:
        lines += ["", run.traceback.rstrip()]
    click.echo("\n".join(lines))
