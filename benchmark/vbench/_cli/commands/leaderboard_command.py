"""``vbench leaderboard``: stored results -> Markdown, CSV and HTML tables and PNG figures."""

from __future__ import annotations

from contextlib import ExitStack
from pathlib import Path

import click

from vbench._cli.commands.options import DEFAULT_DB
from vbench._engine.metrics_catalog import TEST_MEDIAN
from vbench._engine.results import ResultStore, RunRow
from vbench._reporting.figures import (
    ame_curves,
    diagnostic_curves,
    error_boxes,
    recovery_curves,
    seed_spread,
)
from vbench._reporting.leaderboard import Row, build_rows, csv_text, markdown, rows_of
from vbench._reporting.publication import published_sections, write_publication
from vbench._reporting.site import build_site
from vbench._reporting.site.paper import references
from vbench._reporting.site.records import scenario_record, write_record
from vbench._shipping.submitted_runs import SubmittedScenario, read_folder
from vbench.errors import VbenchError


@click.command()
@click.option("--db", "dbs", multiple=True, default=(DEFAULT_DB,), show_default=True,
              type=click.Path(dir_okay=False),
              help="SQLite results database (repeatable: the scenarios of several; each "
                   "scenario must come from one).")
@click.option("--scenario", "scenarios", multiple=True,
              help="Only these scenarios (repeatable; default: all).")
@click.option("--out", "out", default="leaderboard", show_default=True,
              type=click.Path(file_okay=False), help="Folder for the tables and figures.")
@click.option("--figures/--no-figures", default=True, help="Draw the AME and test figures.")
@click.option("--records", "records", default=None, type=click.Path(file_okay=False),
              help="A folder of submitted records (vbench submit): their rows join the "
                   "tables, marked verified (by whom, when) or unverified.")
def leaderboard(dbs: tuple[str, ...], scenarios: tuple[str, ...], out: str,
                figures: bool, records: str | None) -> int:
    """Tables (mean and 95% bootstrap CI over seeds) and figures, one set per scenario.

    README.md and index.html in --out keep the sections of scenarios not published now.
    """
    unique: dict[Path, str] = {}
    for db in dbs:
        unique.setdefault(Path(db).resolve(), db)  # a file named twice is read once
    dbs = tuple(unique.values())
    submitted = read_folder(Path(records)) if records is not None else []
    if submitted and dbs == (DEFAULT_DB,) and not Path(DEFAULT_DB).exists():
        dbs = ()  # records alone
    for db in dbs:
        if not Path(db).exists():
            raise VbenchError(f"{db}: no results database (run a scenario first, or pass --db)")
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        _write(dbs, scenarios, folder, figures, submitted)
    except OSError as exc:
        raise VbenchError(f"{folder}: cannot write the leaderboard ({exc})") from None
    return 0


def _submitted_rows(submitted: list[SubmittedScenario], scenarios: tuple[str, ...],
                    taken: set[tuple[str, str, str]]) -> tuple[list[Row], list[RunRow],
                                                               dict[tuple[str, str, str], str]]:
    """The records' rows (after the databases'), their runs, and each row's mark."""
    rows: list[Row] = []
    runs: list[RunRow] = []
    marks: dict[tuple[str, str, str], str] = {}
    for item in submitted:
        if scenarios and item.record.scenario.name not in scenarios:
            continue
        found = rows_of(item.runs, lambda run: {})
        for row in found:
            key = (row.scenario, row.condition, row.controller)
            if key in taken:
                raise VbenchError(f"{item.file}: {row.scenario} / {row.condition} / "
                                  f"{row.controller} is already on the board (from a database "
                                  f"or another record); give one of them another label")
            taken.add(key)
            marks[key] = item.mark
        rows += found
        runs += item.runs
    return rows, runs, marks


def _write(dbs: tuple[str, ...], scenarios: tuple[str, ...], folder: Path,
           figures: bool, submitted: list[SubmittedScenario]) -> None:
    with ExitStack() as stack:
        rows: list[Row] = []
        source: dict[str, tuple[str, ResultStore]] = {}
        for db in dbs:
            store = stack.enter_context(ResultStore(db))
            found = build_rows(store, scenarios or None)
            for name in sorted({row.scenario for row in found}):
                if name in source:
                    raise VbenchError(f"scenario {name!r} has runs in both {source[name][0]} "
                                      f"and {db}; pass one of them")
                source[name] = (db, store)
            rows += found
        taken = {(row.scenario, row.condition, row.controller) for row in rows}
        extra, extra_runs, marks = _submitted_rows(submitted, scenarios, taken)
        rows += extra
        if not rows:
            raise VbenchError(f"{', '.join(dbs)}: no finished runs"
                              + (f" of {', '.join(scenarios)}" if scenarios else ""))
        names = sorted(set(source) | {row.scenario for row in extra})
        sections = published_sections(folder)
        kept = len(set(sections) - set(names))
        for name in names:
            mine = [row for row in rows if row.scenario == name]
            sections[name] = markdown(mine, name)
            (folder / f"{name}.csv").write_text(csv_text(mine), encoding="utf-8")
            local = source[name][1] if name in source else None
            runs = [] if local is None else local.runs(scenario=name, status="finished")
            write_record(folder, scenario_record(
                name, mine, runs + [run for run in extra_runs if run.scenario == name],
                {key[1:]: mark for key, mark in marks.items() if key[0] == name}))
            if figures and local is not None:
                store = local
                drawn = {
                    "ame": ame_curves(store, runs, folder / f"{name}_ame.png",
                                      f"{name}: AME in training"),
                    "test": error_boxes(store, runs, folder / f"{name}_test.png",
                                        f"{name}: greedy test"),
                    "diagnostics": diagnostic_curves(
                        store, runs, folder / f"{name}_diagnostics.png",
                        f"{name}: controller diagnostics in training"),
                    "seeds": seed_spread(
                        runs, folder / f"{name}_seeds.png",
                        f"{name}: the greedy test median of every seed", TEST_MEDIAN.name,
                        references(runs, TEST_MEDIAN.name)),
                    "recovery": recovery_curves(
                        store, runs, folder / f"{name}_recovery.png",
                        f"{name}: AME around the insults' onset and offset")}
                for kind, done in drawn.items():
                    if not done:  # not this time: a figure of an earlier publication goes
                        (folder / f"{name}_{kind}.png").unlink(missing_ok=True)
        write_publication(folder, sections)
        build_site(folder)
    click.echo(f"wrote {len(rows)} row(s) of {len(names)} scenario(s) to {folder}/"
               + (f" (kept the sections of {kept} other scenario(s))" if kept else ""))
