"""Where a trained controller comes to rest on each probe stimulus, and what it sees there.

For each probe stimulus (a test texture at a depth; with a scene, its objects placed as
the depth places them) the eyes are set at every offset from the target, and the
command the controller would give (:data:`vbench.api.COMMAND_PROBE`) locates where it
comes to rest: the zero crossing, downwards, nearest the target; failing one, the limit
of the vergence range that the command leads to from the target and pushes the eyes
into (it diverges all the way, say). At
the target and at that rest, the backend tells what fills the controller's window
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

    ``rest`` says how it rests: ``"crossing"`` (a downward zero crossing of the command),
    ``"lower limit"`` or ``"upper limit"`` (the command pushes the eyes into that end of
    the vergence range), or ``""`` where it does neither within the offsets searched (then
    the rest fields are NaN and its shares empty).
    """

    texture: int
    depth_m: float
    target_surface: str
    target_depth_m: float
    target_vergence_deg: float
    rest_offset_deg: float
    baseline_m: float
    rest: str = "crossing"
    shares_at_target: Mapping[str, float] = field(default_factory=dict)
    shares_at_rest: Mapping[str, float] = field(default_factory=dict)

    @property
    def rests(self) -> bool:
        return bool(self.rest)

    @property
    def rest_vergence_deg(self) -> float:
        return self.target_vergence_deg + self.rest_offset_deg

    @property
    def rest_distance_m(self) -> float:
        """Where the eyes' optical axes cross at rest, straight ahead (inf when parallel)."""
        return convergence_distance_m(self.baseline_m, self.rest_vergence_deg)

    def main_surface_at_rest(self) -> str:
        """The surface that fills most of the window at rest ("" when it does not rest)."""
        if not self.shares_at_rest:
            return ""
        return max(self.shares_at_rest.items(), key=lambda item: (item[1], item[0]))[0]


def convergence_distance_m(baseline_m: float, vergence_deg: float) -> float:
    """Where the two optical axes cross, straight ahead (inf at or below 0 deg)."""
    half = math.radians(vergence_deg) / 2.0
    if math.isnan(half):
        return math.nan
    return baseline_m / (2.0 * math.tan(half)) if half > 0.0 else math.inf


def _limit_rest(backend: Backend, eyes: Eyes, controller: Controller, target: float,
                offsets_deg: np.ndarray, commands: np.ndarray) -> tuple[float, str]:
    """With no zero crossing: (offset, "lower limit" / "upper limit") of the end of the
    vergence range the command pushes the eyes into and holds them at, trying first the
    way it leads from the target; (NaN, "") for neither."""
    reached = np.flatnonzero(np.isfinite(commands))
    if not reached.size:
        return math.nan, ""
    low, high = backend.vergence_limits
    ends = [(low, "lower limit", -1.0, commands[reached[0]]),
            (high, "upper limit", 1.0, commands[reached[-1]])]
    if commands[reached[np.argmin(np.abs(offsets_deg[reached]))]] > 0.0:
        ends.reverse()
    for limit, name, sign, inside in ends:
        backend.set_vergence(limit)
        command = controller.probe(eyes.observe()).get(COMMAND_PROBE, math.nan)
        if sign * command > 0.0 or (command == 0.0 and sign * inside > 0.0):
            return limit - target, name
    return math.nan, ""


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
    offsets = np.asarray(offsets_deg, dtype=float)
    eyes.set_iteration(None)
    controller.set_training(False)
    found = []
    for index, texture in enumerate(textures.textures):
        for depth in depths_m:
            backend.set_stimulus(texture, float(depth))
            target, _ = eyes.target_vergence_deg()
            hit = backend.gaze_hit()
            commands = np.full(len(offsets), np.nan)
            for column, offset in enumerate(offsets):
                wanted = target + float(offset)
                if math.isclose(backend.set_vergence(wanted), wanted, abs_tol=1e-9):
                    probed = controller.probe(eyes.observe())
                    commands[column] = probed.get(COMMAND_PROBE, math.nan)
            rest, how = settling_offset(offsets, commands), "crossing"
            if not math.isfinite(rest):
                rest, how = _limit_rest(backend, eyes, controller, target, offsets, commands)
            backend.set_vergence(target)
            at_target = dict(backend.surface_shares("left", window, step))
            at_rest: dict[str, float] = {}
            if how:
                backend.set_vergence(target + rest)
                at_rest = dict(backend.surface_shares("left", window, step))
            found.append(Fixation(index, float(depth), hit.surface, hit.depth_m, target, rest,
                                  backend.camera.baseline_m, how, at_target, at_rest))
    return found
