"""``vbench scenarios``: the shipped scenarios (and ``copy`` to start your own from one)."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

import click
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from vbench._cli.commands.options import DEFAULT_DB
from vbench._engine.results import ResultStore
from vbench._host.plugins import default_registry
from vbench._shipping import catalog
from vbench._shipping.catalog_summary import ShippedScenario, summarize_all
from vbench._shipping.estimates import Rates, fit_rates, reference_rates


def _rates(db: str) -> Rates:
    reference = reference_rates()
    if not Path(db).is_file():
        return reference
    with ResultStore(db) as store:
        own = fit_rates(store.runs(status="finished"), f"your runs in {db}")
    return own.merged_over(reference) if own.by_pair else reference


@click.group(invoke_without_command=True)
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
@click.option("--db", default=DEFAULT_DB, show_default=True, type=click.Path(dir_okay=False),
              help="Estimate from the durations of your runs here where it has any.")
@click.pass_context
def scenarios(context: click.Context, as_json: bool, db: str) -> int:
    """List the shipped scenarios and suites: name, description, jobs, estimated
    core-hours (seconds per iteration from the runs in --db, else from vbench's measured
    reference). Run one by name from any folder: vbench run NAME."""
    if context.invoked_subcommand is not None:
        return 0
    rates = _rates(db)
    items = summarize_all(default_registry(), rates)
    if as_json:
        click.echo(json.dumps({"rates": rates.source,
                               "scenarios": [asdict(item) for item in items]}, indent=2))
    else:
        _print(items, rates)
    return 0


def _print(items: list[ShippedScenario], rates: Rates) -> None:
    table = Table(title=f"{len(items)} shipped scenarios (vbench run NAME)")
    for column in ("name", "kind", "jobs", "core-hours", "description"):
        table.add_column(column, justify="right" if column in ("jobs", "core-hours")
                         else "left")
    for item in items:
        hours = "?" if item.core_hours is None else f"{item.core_hours:.2f}"
        text = item.description + (f" [{item.problem}]" if item.problem else "")
        table.add_row(escape(item.name), item.kind,
                      "?" if item.jobs is None else str(item.jobs), hours, escape(text))
    console = Console(width=200)
    console.print(table)
    console.print("core-hours: one CPU per job, at the seconds per iteration of "
                  f"{escape(rates.source)}",
                  highlight=False)


@scenarios.command("copy")
@click.argument("name")
@click.argument("folder", default=".", type=click.Path(file_okay=False))
def copy(name: str, folder: str) -> int:
    """Copy the shipped scenario NAME into FOLDER (default: here) to start your own."""
    target = catalog.copy(name, Path(folder))
    click.echo(f"{target}: copied from the shipped '{name.removesuffix('.toml')}'; run it with "
               f"`vbench run {target}`")
    return 0
