"""The stimulus port's protocol: show a texture at a depth, answered with what is shown.

Requests and replies are YARP bottles (``yarp rpc /vbench/stimulus:i`` works by hand):

- ``show KEY DEPTH`` -> ``shown KEY DEPTH TIME`` (TIME: when it took effect, YARP
  clock) or ``unknown KEY`` when no texture of that key was loaded;
- ``load KEY SIZE PIXELS`` -> ``loaded KEY`` (PIXELS: base64 of SIZE x SIZE float32
  values in [0, 1], row-major);
- ``status`` -> ``shown KEY DEPTH TIME`` or ``none``;
- anything else -> ``fail MESSAGE``.

A key names a texture by its pixels (``name#digest``,
:func:`vbench_robotkit.stimuli.texture_key`): two textures that share a name are not
confused.
"""

from __future__ import annotations

import base64
from typing import Any

import numpy as np

from vbench_robotkit.stimuli import Shown

DEFAULT_PORT = "/vbench/stimulus:i"


def encode_pixels(pixels: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(pixels, dtype=np.float32).tobytes()).decode()


def decode_pixels(size: int, text: str) -> np.ndarray:
    values = np.frombuffer(base64.b64decode(text), dtype=np.float32)
    if values.size != size * size:
        raise ValueError(f"{values.size} values for a {size}x{size} texture")
    return values.reshape(size, size).copy()


def show_request(yarp: Any, key: str, depth_m: float) -> Any:
    bottle = yarp.Bottle()
    bottle.addString("show")
    bottle.addString(key)
    bottle.addFloat64(float(depth_m))
    return bottle


def load_request(yarp: Any, key: str, pixels: np.ndarray) -> Any:
    bottle = yarp.Bottle()
    bottle.addString("load")
    bottle.addString(key)
    bottle.addInt32(int(pixels.shape[0]))
    bottle.addString(encode_pixels(pixels))
    return bottle


def parse_shown(reply: Any) -> Shown | None:
    """The ``shown KEY DEPTH TIME`` of a reply, or None if it says something else."""
    if reply.size() == 4 and reply.get(0).asString() == "shown":
        return Shown(reply.get(1).asString(), reply.get(2).asFloat64(),
                     reply.get(3).asFloat64())
    return None
