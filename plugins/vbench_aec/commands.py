"""``vbench aec figures``: the pictures of what an AEC learned, drawn from its stored state.

A run stores the AEC's state (``controller_state``) and the tuning summary
(``bases_tuning.json``) in its artifact folder; the figures (``bases.png``, every basis,
and ``bases_tuning.png``, the tuning histograms) take seconds to draw, so they are made
here, on request or when publishing, not in every job.
"""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

#: The state file a run stores beside its artifacts (vbench's name for it).
STATE_FILE = "controller_state"
SCALES = ("coarse", "fine")


def stored_dictionaries(state: Path) -> tuple[list[tuple[str, np.ndarray]], int]:
    """Each scale's dictionary in an AEC state file, and the patch side they imply."""
    try:
        with np.load(state) as saved:
            dictionaries = [(scale, saved[f"{scale}_dictionary"]) for scale in SCALES]
    except (OSError, ValueError, KeyError) as exc:
        raise click.ClickException(f"{state}: not an AEC state file ({exc})") from None
    dims = dictionaries[0][1].shape[1]
    patch = math.isqrt(dims // 2)
    if 2 * patch * patch != dims:
        raise click.ClickException(f"{state}: bases of {dims} values are not two square "
                                   f"patches")
    return dictionaries, patch


def draw_figures(state: Path, out: Path) -> list[Path]:
    """Write ``bases.png`` and ``bases_tuning.png`` of ``state`` into ``out``."""
    from vbench_aec.figures import write_bases_image
    from vbench_aec.tuning import plot_tuning

    dictionaries, patch = stored_dictionaries(state)
    out.mkdir(parents=True, exist_ok=True)
    write_bases_image(out / "bases.png", dictionaries, patch)
    return [out / "bases.png", plot_tuning(out / "bases_tuning.png", dictionaries, patch)]


@click.group()
def aec() -> None:
    """The AEC's tools: figures of what a stored run learned."""


@aec.command()
@click.argument("folders", nargs=-1, required=True,
                type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Write the figures here (default: beside each state file).")
def figures(folders: tuple[Path, ...], out: Path | None) -> int:
    """Draw bases.png and bases_tuning.png for each run's artifact folder in FOLDERS
    (results/artifacts/<scenario>/<condition>/<label>/seed<k>)."""
    for folder in folders:
        state = folder / STATE_FILE
        if not state.is_file():
            raise click.ClickException(f"{folder}: no {STATE_FILE} (not an AEC run's "
                                       f"artifact folder?)")
        target = out / folder.name if out is not None and len(folders) > 1 else out or folder
        for path in draw_figures(state, target):
            click.echo(str(path))
    return 0
