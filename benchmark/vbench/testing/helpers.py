"""Public helpers for testing components: synthetic textures and frames, and a viewer that
renders a backend's central windows as the protocol does."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vbench._engine.observation import Eyes, ScheduledPerturbation
from vbench.api import Backend, Perturbation, StereoFrame, Texture
from vbench.imaging import smooth_noise


def noise_texture(size: int = 512, seed: int = 0, smooth: int = 3, name: str = "") -> Texture:
    """A seeded, box-smoothed noise texture in [0, 1]: contrast at every scale a window sees
    (:func:`vbench.imaging.smooth_noise`, read-only)."""
    pixels = smooth_noise(size, seed, smooth)
    pixels.setflags(write=False)
    return Texture(name or f"kit/noise{seed}", pixels)


def shifted_pair(shape: tuple[int, int], shift_px: int = 2, seed: int = 0) -> StereoFrame:
    """A textured stereo frame whose right view is the left one moved ``shift_px`` right."""
    rows, cols = shape
    texture = noise_texture(max(rows, cols) + 2 * abs(shift_px) + 16, seed=seed).pixels
    margin = abs(shift_px) + 8
    left = texture[margin:margin + rows, margin:margin + cols]
    right = texture[margin:margin + rows, margin - shift_px:margin - shift_px + cols]
    return StereoFrame(np.ascontiguousarray(left), np.ascontiguousarray(right))


class Viewer:
    """What a controller of ``window`` (width, height) sees of ``backend``, the right eye
    through ``perturbations`` (all active): the protocol's own observation."""

    def __init__(self, backend: Backend, window: tuple[int, int] | None,
                 perturbations: Sequence[Perturbation] = ()) -> None:
        scheduled = [ScheduledPerturbation(f"p{i}", p) for i, p in enumerate(perturbations)]
        self._eyes = Eyes(backend, scheduled, window)

    def observe(self) -> StereoFrame:
        return self._eyes.observe()

    def full_frame(self) -> StereoFrame:
        """Both whole images, the right one perturbed."""
        return self._eyes.full_frame()

    def target_vergence_deg(self) -> float:
        """The vergence that nulls the disparity at the fixation point, as the protocol
        scores it (a pan moves it)."""
        return self._eyes.target_vergence_deg()[0]
