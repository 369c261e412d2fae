"""The observation layouts: what an agent sees of a stereo frame (public).

The Gymnasium environment (:mod:`vbench.gym`) and the ``policy`` controller plugin both
build their observations here, so a policy trained in the one sees the same arrays in
the other. Importing this module needs no Gymnasium (only :meth:`Layout.space` does).

``stereo``: the central ``window`` x ``window`` px of both eyes, reduced ``levels`` times
by the Gaussian pyramid, as one float32 array of shape (2, H, W) (left, right) in
[0, 1]. ``multiscale``: a dict of the coarse window (``window`` px, reduced ``levels``
times) and the fine one (its central ``fine_window`` px, unreduced), as the AEC sees
them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from vbench.api import StereoFrame
from vbench.imaging import pyramid_matrix, pyramid_reduce

if TYPE_CHECKING:
    from gymnasium import spaces

LayoutKind = Literal["stereo", "multiscale"]
Observation = np.ndarray | dict[str, np.ndarray]


@dataclass(frozen=True)
class Layout:
    """How a frame becomes an observation (see the module docstring)."""

    kind: LayoutKind = "stereo"
    window: int = 128
    levels: int = 0
    fine_window: int = 72

    def __post_init__(self) -> None:
        if self.kind not in ("stereo", "multiscale"):
            raise ValueError(f"observation must be 'stereo' or 'multiscale', got {self.kind!r}")
        if not 1 <= self.window <= 240:
            raise ValueError(f"window must be 1..240 px, got {self.window}")
        if not 0 <= self.levels <= 6:
            raise ValueError(f"levels must be 0..6, got {self.levels}")
        if self.kind == "multiscale" and not 1 <= self.fine_window <= self.window:
            raise ValueError(f"fine_window must be 1..window ({self.window}) px, "
                             f"got {self.fine_window}")

    @property
    def frame_size(self) -> tuple[int, int]:
        """The (width, height) of the stereo frame the layout is cut from."""
        return self.window, self.window

    @property
    def reduced(self) -> int:
        """The side of the (coarse) window after its pyramid reductions."""
        return int(pyramid_matrix(self.window, self.levels).shape[0])

    def space(self) -> spaces.Space[Observation]:
        """The observation space (needs Gymnasium: the extra [gym])."""
        from gymnasium import spaces

        coarse = _box(self.reduced)
        if self.kind == "stereo":
            return coarse
        return spaces.Dict({"coarse": coarse, "fine": _box(self.fine_window)})  # type: ignore[return-value]

    def observe(self, frame: StereoFrame) -> Observation:
        """The observation of ``frame`` (a fresh array or dict of arrays)."""
        coarse = stereo(frame, self.levels)
        if self.kind == "stereo":
            return coarse
        return {"coarse": coarse, "fine": stereo(frame, 0, self.fine_window)}


def _box(side: int) -> spaces.Box:
    from gymnasium import spaces

    return spaces.Box(0.0, 1.0, shape=(2, side, side), dtype=np.float32)


def stereo(frame: StereoFrame, levels: int, crop: int | None = None) -> np.ndarray:
    """(2, H, W) float32 in [0, 1]: both eyes' central ``crop`` px, reduced ``levels`` times."""
    eyes = []
    for image in (frame.left, frame.right):
        if crop is not None:
            r0, c0 = (image.shape[0] - crop) // 2, (image.shape[1] - crop) // 2
            image = image[r0:r0 + crop, c0:c0 + crop]
        eyes.append(pyramid_reduce(image, levels) if levels else image)
    out: np.ndarray = np.clip(np.stack(eyes), 0.0, 1.0).astype(np.float32, copy=False)
    return out
