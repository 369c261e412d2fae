"""``vbench submit``: a scenario's finished runs as a record anyone can verify."""

from __future__ import annotations

from pathlib import Path

import click

from vbench._cli.commands.options import db_option
from vbench._engine.results import ResultStore
from vbench._host.plugins import default_registry
from vbench._shipping.submission import write_submission
from vbench._shipping.submit import build_submission, who
from vbench.errors import VbenchError


@click.command()
@db_option
@click.option("--scenario", default=None, help="The scenario to submit (needed when the "
                                                "database holds several).")
@click.option("--out", "out", required=True, type=click.Path(dir_okay=False),
              help="The record to write (JSON; docs/leaderboard.md describes it).")
@click.option("--submitter", default=None, help="Who submits (default: user@host).")
def submit(db: str, scenario: str | None, out: str, submitter: str | None) -> int:
    """Write a submission record of one scenario's finished runs: the scenario document,
    versions, per-seed metrics, provenance and the hashes of its files."""
    if not Path(db).is_file():
        raise VbenchError(f"{db}: no results database (run a scenario first, or pass --db)")
    with ResultStore(db) as store:
        record = build_submission(store, default_registry(), scenario, submitter or who())
    path = write_submission(record, out)
    click.echo(f"{path}: {len(record.runs)} run(s) of '{record.scenario.name}' "
               f"({len(record.seed_indices())} seed(s)); record {record.digest()[:16]}; "
               f"check it with `vbench verify {path}`")
    return 0
