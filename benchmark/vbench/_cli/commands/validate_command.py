"""``vbench validate FILE...``: check scenarios (or suites) without running them."""

from __future__ import annotations

from pathlib import Path

import click

from vbench._cli.commands.options import announce_located, db_option, set_option
from vbench._engine.suite import plan, scenario_files
from vbench._host.plugins import default_registry


@click.command()
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@set_option
@db_option
def validate(files: tuple[str, ...], overrides: tuple[str, ...], db: str) -> int:
    """Validate FILES (paths, or shipped names: schema, plugins, parameters, start files)
    and list their jobs.

    --db says where the results would go: a start file an earlier scenario of the same
    command would store there is taken as coming."""
    registry = default_registry()
    announce_located(files)
    for item in plan(scenario_files(files), registry, overrides, Path(db).parent / "artifacts"):
        scenario = item.scenario
        jobs = scenario.jobs()
        runs = {job.label: job.controller.seeds for job in jobs}
        controllers = [label if runs[label] is None else f"{label} ({runs[label]} seed(s))"
                       for label in sorted(runs)]
        click.echo(f"{item.path}: ok: scenario '{scenario.name}', "
                   f"{len(scenario.conditions)} condition(s), {len(controllers)} controller(s), "
                   f"{scenario.seeds} seed(s) -> {len(jobs)} job(s)"
                   + (" (starts from an earlier scenario's files)" if item.deferred else ""))
        for line in scenario.warnings:
            click.echo(f"warning: {line}", err=True)
        for condition in scenario.conditions:
            click.echo(f"  condition {condition.id}")
        click.echo(f"  controllers: {', '.join(controllers)}")
    return 0
