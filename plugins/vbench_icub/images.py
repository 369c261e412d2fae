"""RGB images between numpy and YARP ports, without per-pixel loops.

A YARP image row is padded to a multiple of 8 bytes: buffers here are allocated with
that stride and viewed as (height, width, 3) uint8 arrays.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vbench.api import ComponentError

ROW_ALIGN = 8


def padded_buffer(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """A (height, stride) uint8 buffer with YARP's row padding, and its (h, w, 3) view."""
    stride = -(-width * 3 // ROW_ALIGN) * ROW_ALIGN
    raw = np.zeros((height, stride), dtype=np.uint8)
    return raw, raw[:, :width * 3].reshape(height, width, 3)


def gray_to_rgb8(gray: np.ndarray) -> np.ndarray:
    """A float gray image in [0, 1] -> uint8 RGB (the three channels equal)."""
    levels = np.clip(np.rint(gray * 255.0), 0, 255).astype(np.uint8)
    return np.repeat(levels[:, :, None], 3, axis=2)


class ImageWriter:
    """Writes (h, w, 3) uint8 arrays with a timestamp to a ``BufferedPortImageRgb``."""

    def __init__(self, yarp: Any, port: Any, width: int, height: int) -> None:
        self._yarp, self._port = yarp, port
        self._raw, self.pixels = padded_buffer(width, height)
        self._image = yarp.ImageRgb()
        self._image.resize(width, height)  # before setExternal, or copy() reallocates
        self._image.setExternal(self._raw.data, width, height)
        self._count = 0

    def write(self, rgb: np.ndarray, stamp_s: float) -> None:
        """Send ``rgb`` stamped ``stamp_s``.

        Without waiting for the previous write: a reader still busy with it (or one that
        went away mid-transfer) misses this frame instead of holding up every reader.
        """
        self.pixels[...] = rgb
        self._count += 1
        self._port.setEnvelope(self._yarp.Stamp(self._count, stamp_s))
        self._port.prepare().copy(self._image)
        self._port.write(False)


class ImageReader:
    """Copies images read from a YARP port into numpy (one reused buffer)."""

    def __init__(self, yarp: Any, port_name: str, width: int, height: int) -> None:
        self.port_name, self.width, self.height = port_name, width, height
        self._raw, self._pixels = padded_buffer(width, height)
        self._image = yarp.ImageRgb()
        self._image.resize(width, height)
        self._image.setExternal(self._raw.data, width, height)

    def to_array(self, image: Any) -> np.ndarray:
        """A copy of ``image`` (a ``yarp.ImageRgb``) as (h, w, 3) uint8."""
        if image.width() != self.width or image.height() != self.height:
            raise ComponentError(f"camera {self.port_name} sends {image.width()}x"
                                 f"{image.height()} images, expected {self.width}x"
                                 f"{self.height} (set the backend's width and height)")
        self._image.copy(image)
        return self._pixels.copy()
