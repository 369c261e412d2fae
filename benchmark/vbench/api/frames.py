"""What a controller sees and what a backend shows: frames, textures, the gaze's first hit."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

Eye = Literal["left", "right"]


@dataclass(frozen=True)
class StereoFrame:
    """The two central windows (float32 gray, same shape): all a controller sees."""

    left: np.ndarray
    right: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.left.shape[0]), int(self.left.shape[1]))


@dataclass(frozen=True)
class Texture:
    """A square float32 gray image in [0, 1] to paint on the stimulus plane."""

    name: str
    pixels: np.ndarray


@dataclass(frozen=True)
class TextureSet:
    """A named, ordered set of textures, with where they come from."""

    name: str
    textures: tuple[Texture, ...]
    source: str = ""

    def __len__(self) -> int:
        return len(self.textures)


@dataclass(frozen=True)
class GazeHit:
    """Where the cyclopean gaze ray (from midway between the eyes, straight ahead of the
    head) first meets a surface: its distance (= its depth, m) and which surface it is
    (``"stimulus"``: the stimulus plane; ``"scene.objects.N"``: object N of the scene)."""

    depth_m: float
    surface: str
