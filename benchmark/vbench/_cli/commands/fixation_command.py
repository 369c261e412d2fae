"""``vbench fixation``: where stored controllers come to rest per stimulus, what they see."""

from __future__ import annotations

import csv
import io
from collections import Counter
from collections.abc import Mapping
from pathlib import Path

import click
import numpy as np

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
from vbench._reporting.figures import fixation_figure
from vbench._reporting.fixation import Fixation, probe_fixations
from vbench._reporting.landscape import offsets_from_text
from vbench.api import TextureSet
from vbench.errors import VbenchError

COLUMNS = ["scenario", "condition", "controller", "seed", "texture", "depth_m",
           "target_surface", "target_depth_m", "target_vergence_deg", "rest", "rest_offset_deg",
           "rest_vergence_deg", "rest_distance_m", "rest_main_surface", "shares_at_target",
           "shares_at_rest"]


@click.command()
@db_option
@run_filters
@click.option("--offsets", default="-8:4:0.25", show_default=True, metavar="START:STOP:STEP",
              help="Vergence offsets from the target searched for the rest, deg.")
@click.option("--depths", default="0.5,1.0,1.5", show_default=True, metavar="D1,D2,...",
              help="Stimulus depths, m (every test texture at each; with a scene, its "
                   "objects placed as each depth places them).")
@click.option("--step", default=4, show_default=True, type=click.IntRange(1, 64),
              help="Sample one pixel in STEP each way for the window's surfaces.")
@click.option("--out", "out", default="leaderboard", show_default=True,
              type=click.Path(file_okay=False), help="Folder for the CSV and the figure.")
def fixation(db: str, scenarios: tuple[str, ...], conditions: tuple[str, ...],
             controllers: tuple[str, ...], offsets: str, depths: str, step: int,
             out: str) -> int:
    """Where each stored controller comes to rest on each stimulus, and what fills its view.

    Rebuilds every finished run, shows it each test texture at each depth, finds where
    the command it would give crosses zero nearest the target (its rest), and asks the
    backend which surfaces fill the controller's window at the target and at the rest
    (in a scene: the object the gaze meets, or the background). Writes
    SCENARIO_fixation.csv and SCENARIO_fixation.png.
    """
    offsets_deg = parse_option(offsets_from_text, offsets, "--offsets")
    depths_m = parse_option(depths_from_text, depths, "--depths")

    def probe(parts: Components, textures: TextureSet) -> list[Fixation]:
        return probe_fixations(parts.backend, parts.eyes, parts.controller, textures,
                               depths_m, offsets_deg, step)
    results = probe_stored_runs(db, scenarios, conditions, controllers, probe)
    if not results:
        raise VbenchError("none of the matching runs could be probed")
    write_per_scenario(out, results, _write, "fixations")
    return 0


def _shares(shares: Mapping[str, float]) -> str:
    return " ".join(f"{name}={share:.3f}" for name, share in shares.items())


def _write(folder: Path, scenario: str, probed: list[tuple[RunRow, list[Fixation]]]) -> None:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for run, found in probed:
        for item in found:
            writer.writerow([scenario, run.condition, run.controller, run.seed_index,
                             item.texture, f"{item.depth_m:g}", item.target_surface,
                             f"{item.target_depth_m:.6g}", f"{item.target_vergence_deg:.6g}",
                             item.rest or "none", f"{item.rest_offset_deg:.6g}",
                             f"{item.rest_vergence_deg:.6g}",
                             f"{item.rest_distance_m:.6g}", item.main_surface_at_rest(),
                             _shares(item.shares_at_target), _shares(item.shares_at_rest)])
    (folder / f"{scenario}_fixation.csv").write_text(buffer.getvalue(), encoding="utf-8")
    fixation_figure([(f"{run.condition} / {run.controller} / seed {run.seed_index}", found)
                     for run, found in probed], folder / f"{scenario}_fixation.png",
                    f"{scenario}: where the trained controllers come to rest")
    click.echo(f"{scenario}: the rest, deg from the target (median), and what fills the "
               "window there")
    for run, found in probed:
        resting = [item for item in found if item.rests]
        offsets = [item.rest_offset_deg for item in resting]
        median = f"{float(np.median(offsets)):+.2f}" if offsets else "none"
        surfaces = Counter(item.main_surface_at_rest() for item in resting)
        filled = ", ".join(f"{name} {count}/{len(found)}"
                           for name, count in surfaces.most_common())
        on_target = sum(1 for item in resting
                        if item.main_surface_at_rest() == item.target_surface)
        kinds = Counter(item.rest or "none" for item in found)
        how = ", ".join(f"{kind} {count}" for kind, count in sorted(kinds.items()))
        click.echo(f"  {run.condition} / {run.controller} / seed {run.seed_index}: "
                   f"{median} ({len(resting)}/{len(found)} rest: {how}; mostly in view "
                   f"there: {filled or '-'}; the target's surface: {on_target}/{len(found)})")
    if any(not item.rests for _, found in probed for item in found):
        click.echo("  (none: the command neither crosses zero within --offsets nor pushes "
                   "the eyes into a limit of their range)")
