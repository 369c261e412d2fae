"""What a trained controller makes of frames at known vergence offsets from the target.

For each probe stimulus (a texture of the test set at a depth) the eyes are set at
target + offset for every offset, and :meth:`Controller.probe` reports what the
controller makes of the frame: for an AEC its reconstruction error per scale (the
minimum should sit at offset 0) and the command it would give (which should cross zero
there, downwards). A bias or a flat scale shows at a glance: the diagnosis the perturbed
runs need (docs/reproduction.md).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vbench._engine.observation import Eyes
from vbench.api import Backend, Controller, TextureSet


@dataclass(frozen=True)
class Landscape:
    """Probe values per stimulus and offset: ``values[name]`` is (stimuli, offsets).

    NaN where the vergence could not be set (beyond the backend's limits).
    """

    offsets_deg: np.ndarray
    values: dict[str, np.ndarray]

    def complete(self, name: str) -> np.ndarray:
        """The stimuli probed at every offset (a mean over a changing set would step)."""
        return np.asarray(np.all(np.isfinite(self.values[name]), axis=1))

    def mean(self, name: str) -> np.ndarray:
        """The mean over the complete stimuli at each offset (NaN if there are none)."""
        rows = self.values[name][self.complete(name)]
        if not len(rows):
            return np.full(self.offsets_deg.shape, np.nan)
        return np.asarray(rows.mean(axis=0))


def offsets_from_text(text: str) -> np.ndarray:
    """``"-6:6:0.25"`` (start:stop:step, both ends included) -> the offsets in degrees."""
    try:
        start, stop, step = (float(part) for part in text.split(":"))
    except ValueError:
        raise ValueError(f"offsets must be START:STOP:STEP in degrees, got {text!r}") from None
    if not (step > 0 and stop >= start) or (stop - start) / step > 10_000:
        raise ValueError(f"offsets {text!r}: need STEP > 0, STOP >= START and at most "
                         f"10,000 points")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(count)


def probe_landscape(backend: Backend, eyes: Eyes, controller: Controller,
                    textures: TextureSet, depths_m: Sequence[float],
                    offsets_deg: np.ndarray) -> Landscape:
    """Probe ``controller`` at every offset, for every texture at every depth.

    The perturbations act as in the test (as training left them: one removed by its offset
    is off, a ramp at its end value); the offsets are from the target they leave.
    """
    eyes.set_iteration(None)
    controller.set_training(False)
    stimuli = [(texture, depth) for texture in textures.textures for depth in depths_m]
    values: dict[str, np.ndarray] = {}
    for row, (texture, depth) in enumerate(stimuli):
        backend.set_stimulus(texture, float(depth))
        target, _ = eyes.target_vergence_deg()
        for column, offset in enumerate(offsets_deg):
            wanted = target + float(offset)
            if not math.isclose(backend.set_vergence(wanted), wanted, abs_tol=1e-9):
                continue
            for name, value in controller.probe(eyes.observe()).items():
                table = values.get(name)
                if table is None:
                    table = values[name] = np.full((len(stimuli), len(offsets_deg)), np.nan)
                table[row, column] = value
    return Landscape(np.asarray(offsets_deg, dtype=np.float64), values)


def settling_offset(offsets_deg: np.ndarray, command_deg: np.ndarray) -> float:
    """Where a command curve crosses zero downwards nearest to offset 0 (NaN: nowhere).

    That is where a controller following the command comes to rest: a bias if not 0.
    """
    best = math.nan
    finite = np.isfinite(command_deg)
    x, y = offsets_deg[finite], command_deg[finite]
    nonzero = np.flatnonzero(y != 0.0)
    for a, b in itertools.pairwise(nonzero):
        if not (y[a] > 0.0 > y[b]):
            continue
        if b == a + 1:  # a sign change between two samples
            crossing = x[a] + (x[b] - x[a]) * y[a] / (y[a] - y[b])
        else:  # a run of zero commands: the middle of the dead band
            crossing = 0.5 * (x[a + 1] + x[b - 1])
        if math.isnan(best) or abs(crossing) < abs(best):
            best = float(crossing)
    return best
