"""What each factory gets besides its parameters: seeds, the camera, texture sets, workers."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vbench.api.frames import TextureSet
from vbench.errors import ComponentError
from vbench.geometry import CameraModel

#: ``textures(reference)``: the texture set a reference names (``"natural-holdout"``,
#: ``"folder:/data"``), built by the plugin that registers it; raises
#: :class:`~vbench.errors.ComponentError` naming what is available for an unknown one.
TextureResolver = Callable[[str], TextureSet]


def no_texture_sets(reference: str) -> TextureSet:
    """The resolver of a context built without one: every texture set is unknown."""
    raise ComponentError(f"texture set '{reference}' cannot be loaded here: the backend was "
                         "built with a BackendContext without texture sets (give it "
                         "textures=vbench.components.texture_set for the installed plugins')")


@dataclass(frozen=True)
class BackendContext:
    """A backend's seed (its own stream of the job's seed), the job's seed index, and the
    texture sets of the registry the job uses (``textures``: for a scene's textures; see
    :func:`vbench.scene.scene_texture`)."""

    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0
    textures: TextureResolver = no_texture_sets


@dataclass(frozen=True)
class PerturbationContext:
    """The camera whose images the perturbation transforms, and its own seed stream."""

    camera: CameraModel
    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0


@dataclass(frozen=True)
class ControllerContext:
    """A controller's random generator and the seed it is built from.

    ``rng`` is ``default_rng(seed)``; a controller that needs more independent streams
    takes them from ``seed.spawn(n)`` (not ``default_rng(seed)``, which repeats ``rng``).
    ``seed_index`` is the job's seed number (0 .. seeds - 1).
    """

    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0


@dataclass(frozen=True)
class TextureSetContext:
    """How the scenario named the set (``"name"`` or ``"name:argument"``): for messages."""

    reference: str


@dataclass(frozen=True)
class ExecutorContext:
    """Command-line settings every executor honours: ``workers`` is ``--jobs``."""

    workers: int = 1
