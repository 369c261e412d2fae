"""``vbench validate FILE``: check a scenario without running it."""

from __future__ import annotations

import click

from vbench.commands.options import set_option
from vbench.plugins import default_registry
from vbench.scenario import load_scenario


@click.command()
@click.argument("scenario_file", type=click.Path(dir_okay=False))
@set_option
def validate(scenario_file: str, overrides: tuple[str, ...]) -> int:
    """Validate SCENARIO_FILE (schema, plugins, parameters) and list its jobs."""
    scenario = load_scenario(scenario_file, default_registry(), overrides)
    jobs = scenario.jobs()
    controllers = sorted({job.label for job in jobs})
    click.echo(f"{scenario_file}: ok: scenario '{scenario.name}', "
               f"{len(scenario.conditions)} condition(s), {len(controllers)} controller(s), "
               f"{scenario.seeds} seed(s) -> {len(jobs)} job(s)")
    for condition in scenario.conditions:
        click.echo(f"  condition {condition.id}")
    click.echo(f"  controllers: {', '.join(controllers)}")
    return 0
