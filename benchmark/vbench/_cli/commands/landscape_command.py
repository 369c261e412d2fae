"""``vbench landscape``: probe stored controllers at known offsets from the target."""

from __future__ import annotations

import csv
import io
import math
import sys
from pathlib import Path
from typing import Any

import click
import numpy as np
from threadpoolctl import threadpool_limits

from vbench._cli.commands.options import db_option
from vbench._engine.results import ResultStore, RunRow
from vbench._engine.stored_run import restored, stored_job
from vbench._host.plugins import Registry, default_registry
from vbench._host.textures import load_texture_set
from vbench._reporting.figures import landscape_figure
from vbench._reporting.landscape import (
    Landscape,
    offsets_from_text,
    probe_landscape,
    settling_offset,
)
from vbench.api import COMMAND_PROBE
from vbench.errors import VbenchError


@click.command()
@db_option
@click.option("--scenario", "scenarios", multiple=True,
              help="Only these scenarios (repeatable; default: all).")
@click.option("--condition", "conditions", multiple=True, help="Only these condition ids.")
@click.option("--controller", "controllers", multiple=True, help="Only these controller labels.")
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
    offsets_deg = _parse(offsets_from_text, offsets, "--offsets")
    depths_m = _parse(_depths, depths, "--depths")
    if not Path(db).exists():
        raise VbenchError(f"{db}: no results database (run a scenario first, or pass --db)")
    folder = Path(out)
    with ResultStore(db) as store:
        runs = [run for run in store.runs(status="finished")
                if (not scenarios or run.scenario in scenarios)
                and (not conditions or run.condition in conditions)
                and (not controllers or run.controller in controllers)]
        if not runs:
            raise VbenchError(f"{db}: no finished runs match")
        registry = default_registry()
        results: dict[str, list[tuple[RunRow, Landscape]]] = {}
        with click.progressbar(runs, label="probing", file=sys.stderr,
                               show_pos=True) as bar:
            for run in bar:
                try:
                    probed = _probe(store, run, registry, depths_m, offsets_deg)
                except Exception as exc:  # a plugin that fails skips its run, not the rest
                    click.echo(f"\n{run.scenario} / {run.condition} / {run.controller} / seed "
                               f"{run.seed_index}: cannot probe: {type(exc).__name__}: {exc}",
                               err=True)
                    continue
                if probed.values:
                    results.setdefault(run.scenario, []).append((run, probed))
    if not results:
        raise VbenchError("none of the matching controllers reports anything to probe")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for scenario, probed_runs in results.items():
            _write(folder, scenario, probed_runs)
    except OSError as exc:
        raise VbenchError(f"{folder}: cannot write the landscape ({exc})") from None
    return 0


def _parse(parser: Any, text: str, option: str) -> Any:
    try:
        return parser(text)
    except ValueError as exc:
        raise VbenchError(f"{option}: {exc}") from None


def _depths(text: str) -> list[float]:
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise ValueError(f"expected comma-separated depths in metres, got {text!r}") from None
    if not values or any(not (0.0 < v < math.inf) for v in values):
        raise ValueError(f"depths must be positive metres, got {text!r}")
    return values


def _probe(store: ResultStore, run: RunRow, registry: Registry, depths_m: list[float],
           offsets_deg: np.ndarray) -> Landscape:
    with threadpool_limits(limits=1), restored(store, run, registry) as parts:
        textures = load_texture_set(registry, stored_job(run, registry).textures.test)
        return probe_landscape(parts.backend, parts.eyes, parts.controller, textures,
                               depths_m, offsets_deg)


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
