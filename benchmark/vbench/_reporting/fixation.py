"""Where a trained controller comes to rest on each probe stimulus, and what it sees there.

For each probe stimulus (a test texture at a depth; with a scene, its objects placed as
the depth places them) the eyes are set at every offset from the target, and the
command the controller would give (:data:`vbench.api.COMMAND_PROBE`) locates where it
comes to rest: the zero crossing, downwards, nearest the target. At the target and at
that rest, the backend tells what fills the controller's window
(:meth:`vbench.api.Backend.surface_shares`). On a plane the rest is a bias; in a scene
it also says which surface the controller fixates: the one the gaze ray meets (the
target), or the one that fills its view.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from vbench._engine.observation import Eyes
from vbench._reporting.landscape import settling_offset
from vbench.api import COMMAND_PROBE, Backend, Controller, TextureSet


@dataclass(frozen=True)
class Fixation:
    """One probe stimulus: the target, where the controller comes to rest, what it sees.

    ``rest_offset_deg`` is NaN where the command never crosses zero downwards (then the
    rest fields are NaN and its shares empty).
    """

    texture: int
    depth_m: float
    target_surface: str
    target_depth_m: float
    target_vergence_deg: float
    rest_offset_deg: float
    rest_vergence_deg: float
    rest_distance_m: float
    shares_at_target: Mapping[str, float] = field(default_factory=dict)
    shares_at_rest: Mapping[str, float] = field(default_factory=dict)

    @property
    def rests(self) -> bool:
        return math.isfinite(self.rest_offset_deg)

    def main_surface_at_rest(self) -> str:
        """The surface that fills most of the window at rest ("" when it does not rest)."""
        if not self.shares_at_rest:
            return ""
        return max(self.shares_at_rest.items(), key=lambda item: (item[1], item[0]))[0]


def convergence_distance_m(baseline_m: float, vergence_deg: float) -> float:
    """Where the two optical axes cross, straight ahead (inf at or below 0 deg)."""
    half = math.radians(vergence_deg) / 2.0
    return baseline_m / (2.0 * math.tan(half)) if half > 0.0 else math.inf


def probe_fixations(backend: Backend, eyes: Eyes, controller: Controller,
                    textures: TextureSet, depths_m: Sequence[float],
                    offsets_deg: np.ndarray, step: int = 4) -> list[Fixation]:
    """Probe ``controller`` on every texture at every depth (see the module docstring).

    The window is the controller's (its ``observation_size``, central) in the left eye,
    sampled one pixel in ``step`` each way.
    """
    if controller.observation_size is None:
        raise ValueError("the controller looks at nothing (no observation_size)")
    window = backend.camera.central_box(*controller.observation_size)
    eyes.set_iteration(None)
    controller.set_training(False)
    found = []
    for index, texture in enumerate(textures.textures):
        for depth in depths_m:
            backend.set_stimulus(texture, float(depth))
            target, _ = eyes.target_vergence_deg()
            hit = backend.gaze_hit()
            commands = np.full(len(offsets_deg), np.nan)
            for column, offset in enumerate(offsets_deg):
                wanted = target + float(offset)
                if math.isclose(backend.set_vergence(wanted), wanted, abs_tol=1e-9):
                    probed = controller.probe(eyes.observe())
                    commands[column] = probed.get(COMMAND_PROBE, math.nan)
            backend.set_vergence(target)
            at_target = dict(backend.surface_shares("left", window, step))
            rest = settling_offset(np.asarray(offsets_deg, dtype=float), commands)
            at_rest: dict[str, float] = {}
            rest_vergence = math.nan
            if math.isfinite(rest):
                rest_vergence = backend.set_vergence(target + rest)
                at_rest = dict(backend.surface_shares("left", window, step))
            found.append(Fixation(
                index, float(depth), hit.surface, hit.depth_m, target, rest, rest_vergence,
                convergence_distance_m(backend.camera.baseline_m, rest_vergence)
                if math.isfinite(rest_vergence) else math.nan, at_target, at_rest))
    return found
