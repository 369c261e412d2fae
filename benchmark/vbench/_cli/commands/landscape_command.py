"""``vbench landscape``: probe stored controllers at known offsets from the target."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import click

from vbench._cli.commands.options import db_option
from vbench._cli.commands.probing import (
    depths_from_text,
    parse_option,
    probe_stored_runs,
    run_filters,
    write_per_scenario,
)
from vbench._engine.job_run import Components
from vbench._engine.results import RunRow
from vbench._reporting.figures import landscape_figure
from vbench._reporting.landscape import (
    Landscape,
    offsets_from_text,
    probe_landscape,
    settling_offset,
)
from vbench.api import COMMAND_PROBE, TextureSet
from vbench.errors import VbenchError


@click.command()
@db_option
@run_filters
@click.option("--offsets", default="-5:5:0.25", show_default=True, metavar="START:STOP:STEP",
              help="Vergence offsets from the target, deg.")
@click.option("--depths", default="0.5,0.55,0.6", show_default=True, metavar="D1,D2,...",
              help="Plane depths of the probe stimuli, m (every test texture at each; near "
                   "enough that the eyes can diverge by the largest negative offset).")
@click.option("--out", "out", default="leaderboard", show_default=True,
              type=click.Path(file_okay=False), help="Folder for the CSV and the figures.")
def landscape(db: str, scenarios: tuple[str, ...], conditions: tuple[str, ...],
              controllers: tuple[str, ...], offsets: str, depths: str, out: str) -> int:
    """What each stored controller makes of frames at known vergence offsets.

    Rebuilds every finished run (backend, perturbations, controller with its learned
    state), shows it each test texture at each depth at offsets from the target (by
    default -5 to +5 deg), and plots what it reports (e.g. reconstruction error per
    scale, the command it would give). Writes SCENARIO_landscape.csv and .png.
    """
    offsets_deg = parse_option(offsets_from_text, offsets, "--offsets")
    depths_m = parse_option(depths_from_text, depths, "--depths")

    def probe(parts: Components, textures: TextureSet) -> Landscape:
        return probe_landscape(parts.backend, parts.eyes, parts.controller, textures,
                               depths_m, offsets_deg)
    results = {scenario: [(run, found) for run, found in probed if found.values]
               for scenario, probed in probe_stored_runs(db, scenarios, conditions,
                                                         controllers, probe).items()}
    results = {scenario: probed for scenario, probed in results.items() if probed}
    if not results:
        raise VbenchError("none of the matching controllers reports anything to probe")
    write_per_scenario(out, results, _write, "landscape")
    return 0


def _write(folder: Path, scenario: str, probed: list[tuple[RunRow, Landscape]]) -> None:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["scenario", "condition", "controller", "seed", "name", "offset_deg",
                     "mean", "stimuli"])
    curves = []
    for run, found in probed:
        complete = {name: found.complete(name) for name in sorted(found.values)}
        means = {name: found.mean(name) for name in complete}
        if not all(rows.any() for rows in complete.values()):
            click.echo(f"{run.condition} / {run.controller} / seed {run.seed_index}: no "
                       f"stimulus could be probed at every offset (the eyes cannot diverge "
                       f"that far): choose nearer --depths or narrower --offsets", err=True)
        curves.append((run, found.offsets_deg, means))
        for name, mean in means.items():
            count = int(complete[name].sum())
            for offset, value in zip(found.offsets_deg, mean, strict=True):
                writer.writerow([scenario, run.condition, run.controller, run.seed_index, name,
                                 f"{offset:g}", f"{value:.6g}", count])
    (folder / f"{scenario}_landscape.csv").write_text(buffer.getvalue(), encoding="utf-8")
    landscape_figure([(run.condition, run.controller, offsets, means)
                      for run, offsets, means in curves], folder / f"{scenario}_landscape.png",
                     f"{scenario}: what the trained controllers make of known offsets")
    click.echo(f"{scenario}: where the command comes to rest (deg from the target)")
    for run, offsets, means in curves:
        if COMMAND_PROBE in means:
            rest = settling_offset(offsets, means[COMMAND_PROBE])
            where = "nowhere" if math.isnan(rest) else f"{rest:+.2f}"
            click.echo(f"  {run.condition} / {run.controller} / seed {run.seed_index}: {where}")
    click.echo(f"wrote {folder / f'{scenario}_landscape.csv'} and .png")
