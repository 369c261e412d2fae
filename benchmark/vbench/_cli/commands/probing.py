"""What the probing commands (``landscape``, ``fixation``) share: the options that pick
stored runs, the runs they pick, and a loop that rebuilds and probes each of them."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click
from threadpoolctl import threadpool_limits

from vbench._engine.job_run import Components
from vbench._engine.results import ResultStore, RunRow
from vbench._engine.stored_run import restored, stored_job
from vbench._host.plugins import Registry, default_registry
from vbench._host.textures import load_texture_set
from vbench.api import TextureSet
from vbench.errors import VbenchError

T = TypeVar("T")
Probe = Callable[[Components, TextureSet], T]


def run_filters(function: Callable[..., Any]) -> Callable[..., Any]:
    """``--scenario``, ``--condition`` and ``--controller`` (each repeatable)."""
    for option in (
            click.option("--controller", "controllers", multiple=True,
                         help="Only these controller labels."),
            click.option("--condition", "conditions", multiple=True,
                         help="Only these condition ids."),
            click.option("--scenario", "scenarios", multiple=True,
                         help="Only these scenarios (repeatable; default: all).")):
        function = option(function)
    return function


def parse_option(parser: Callable[[str], Any], text: str, option: str) -> Any:
    """``parser(text)``, a ValueError becoming a message that names ``option``."""
    try:
        return parser(text)
    except ValueError as exc:
        raise VbenchError(f"{option}: {exc}") from None


def depths_from_text(text: str) -> list[float]:
    """``"0.5,1.0"`` -> the depths in metres, each positive."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise ValueError(f"expected comma-separated depths in metres, got {text!r}") from None
    if not values or any(not (0.0 < v < math.inf) for v in values):
        raise ValueError(f"depths must be positive metres, got {text!r}")
    return values


def probe_stored_runs(db: str, scenarios: tuple[str, ...], conditions: tuple[str, ...],
                      controllers: tuple[str, ...], probe: Probe[T]
                      ) -> dict[str, list[tuple[RunRow, T]]]:
    """Per scenario, each matching finished run with what ``probe`` made of it (rebuilt,
    on one BLAS thread, with its test textures). A run that cannot be probed is named
    and skipped; the others go on."""
    if not Path(db).exists():
        raise VbenchError(f"{db}: no results database (run a scenario first, or pass --db)")
    results: dict[str, list[tuple[RunRow, T]]] = {}
    with ResultStore(db) as store:
        runs = [run for run in store.runs(status="finished")
                if (not scenarios or run.scenario in scenarios)
                and (not conditions or run.condition in conditions)
                and (not controllers or run.controller in controllers)]
        if not runs:
            raise VbenchError(f"{db}: no finished runs match")
        registry = default_registry()
        with click.progressbar(runs, label="probing", file=sys.stderr, show_pos=True) as bar:
            for run in bar:
                try:
                    found = _probe_one(store, run, registry, probe)
                except Exception as exc:  # a plugin that fails skips its run, not the rest
                    click.echo(f"\n{run.scenario} / {run.condition} / {run.controller} / seed "
                               f"{run.seed_index}: cannot probe: {type(exc).__name__}: {exc}",
                               err=True)
                    continue
                results.setdefault(run.scenario, []).append((run, found))
    return results


def _probe_one(store: ResultStore, run: RunRow, registry: Registry, probe: Probe[T]) -> T:
    with threadpool_limits(limits=1), restored(store, run, registry) as parts:
        textures = load_texture_set(registry, stored_job(run, registry).textures.test)
        return probe(parts, textures)


def write_per_scenario(out: str, results: dict[str, list[tuple[RunRow, T]]],
                       write: Callable[[Path, str, list[tuple[RunRow, T]]], None],
                       what: str) -> None:
    """``write(folder, scenario, probed)`` for each scenario into the folder ``out``."""
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for scenario, probed in results.items():
            write(folder, scenario, probed)
    except OSError as exc:
        raise VbenchError(f"{folder}: cannot write the {what} ({exc})") from None
