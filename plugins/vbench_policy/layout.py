"""The observation a policy sees: the same arrays as vbench's Gymnasium environment.

``stereo``: the central ``window`` px of both eyes reduced ``levels`` times by the
Gaussian pyramid, float32 (2, H, W) in [0, 1]; ``multiscale``: ``{"coarse": that,
"fine": the central fine_window px, unreduced}``. (The core's ``vbench.gym.layout``
builds them the same way; tests/gym checks that both give identical arrays.)
"""

from __future__ import annotations

import numpy as np

from vbench.api import StereoFrame
from vbench.imaging import pyramid_reduce

Observation = np.ndarray | dict[str, np.ndarray]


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


def observe(frame: StereoFrame, kind: str, levels: int, fine_window: int) -> Observation:
    """The observation of ``frame`` in the layout ``kind``."""
    coarse = stereo(frame, levels)
    if kind == "stereo":
        return coarse
    return {"coarse": coarse, "fine": stereo(frame, 0, fine_window)}
