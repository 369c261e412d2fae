"""``vbench leaderboard``: stored results -> Markdown, CSV and HTML tables and PNG figures."""

from __future__ import annotations

from contextlib import ExitStack
from pathlib import Path

import click

from vbench.commands.options import DEFAULT_DB
from vbench.errors import VbenchError
from vbench.figures import ame_curves, diagnostic_curves, error_boxes, recovery_curves
from vbench.leaderboard import Row, build_rows, csv_text, markdown
from vbench.publication import published_sections, write_publication
from vbench.results import ResultStore
from vbench.site import build_site
from vbench.site.records import scenario_record, write_record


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
def leaderboard(dbs: tuple[str, ...], scenarios: tuple[str, ...], out: str,
                figures: bool) -> int:
    """Tables (mean and 95% bootstrap CI over seeds) and figures, one set per scenario.

    README.md and index.html in --out keep the sections of scenarios not published now.
    """
    unique: dict[Path, str] = {}
    for db in dbs:
        unique.setdefault(Path(db).resolve(), db)  # a file named twice is read once
    dbs = tuple(unique.values())
    for db in dbs:
        if not Path(db).exists():
            raise VbenchError(f"{db}: no results database (run a scenario first, or pass --db)")
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        _write(dbs, scenarios, folder, figures)
    except OSError as exc:
        raise VbenchError(f"{folder}: cannot write the leaderboard ({exc})") from None
    return 0


def _write(dbs: tuple[str, ...], scenarios: tuple[str, ...], folder: Path,
           figures: bool) -> None:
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
        if not rows:
            raise VbenchError(f"{', '.join(dbs)}: no finished runs"
                              + (f" of {', '.join(scenarios)}" if scenarios else ""))
        names = sorted(source)
        sections = published_sections(folder)
        kept = len(set(sections) - set(names))
        for name in names:
            mine = [row for row in rows if row.scenario == name]
            sections[name] = markdown(mine, name)
            (folder / f"{name}.csv").write_text(csv_text(mine), encoding="utf-8")
            store = source[name][1]
            runs = store.runs(scenario=name, status="finished")
            write_record(folder, scenario_record(name, mine, runs))
            if figures:
                drawn = {
                    "ame": ame_curves(store, runs, folder / f"{name}_ame.png",
                                      f"{name}: AME in training"),
                    "test": error_boxes(store, runs, folder / f"{name}_test.png",
                                        f"{name}: greedy test"),
                    "diagnostics": diagnostic_curves(
                        store, runs, folder / f"{name}_diagnostics.png",
                        f"{name}: controller diagnostics in training"),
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
