"""sensor_msgs/Image to and from numpy: mono8, rgb8 and bgr8 read, any other refused."""

from __future__ import annotations

import array
from typing import Any

import numpy as np

from vbench.api import ComponentError
from vbench.imaging import to_gray
from vbench_ros2.ros_env import set_stamp

#: Channels of the encodings the backend reads.
CHANNELS = {"mono8": 1, "rgb8": 3, "bgr8": 3}


def to_gray_frame(message: Any, topic: str, width: int, height: int) -> np.ndarray:
    """The image of ``message`` as float32 gray in [0, 1]; ComponentError naming ``topic``.

    Refused: an encoding other than mono8, rgb8 or bgr8 (named), another size than
    ``width`` x ``height``, or a buffer shorter than its rows.
    """
    encoding = str(message.encoding)
    channels = CHANNELS.get(encoding)
    if channels is None:
        raise ComponentError(f"camera {topic} sends images encoded {encoding!r}; the ros2 "
                             f"backend reads {', '.join(CHANNELS)}")
    if message.width != width or message.height != height:
        raise ComponentError(f"camera {topic} sends {message.width}x{message.height} images, "
                             f"expected {width}x{height} (set the backend's width and height)")
    row = width * channels
    step = int(message.step) or row
    data = np.frombuffer(message.data, dtype=np.uint8)
    if step < row or data.size < step * (height - 1) + row:
        raise ComponentError(f"camera {topic}: an image of {data.size} bytes is too short for "
                             f"{height} rows of {row} (step {step})")
    rows = np.lib.stride_tricks.as_strided(data, (height, row), (step, 1))
    pixels = rows.reshape(height, width, channels) if channels == 3 else rows
    if encoding == "bgr8":
        pixels = pixels[:, :, ::-1]
    return to_gray(pixels)


#: What ``vbench ros2 sim`` can send: the three read, and rgba8 (a client must refuse it).
SIM_ENCODINGS = {**CHANNELS, "rgba8": 4}


def gray_message(ros: Any, gray: np.ndarray, encoding: str, stamp_s: float,
                 frame_id: str) -> Any:
    """A sensor_msgs/Image of a float gray image in [0, 1], in ``encoding``, stamped."""
    levels = np.clip(np.rint(gray * 255.0), 0, 255).astype(np.uint8)
    channels = SIM_ENCODINGS[encoding]
    pixels = levels if channels == 1 else np.repeat(levels[:, :, None], channels, axis=2)
    if channels == 4:
        pixels[:, :, 3] = 255
    height, width = levels.shape
    message = ros.Image()
    set_stamp(message.header, stamp_s)
    message.header.frame_id = frame_id
    message.height, message.width = height, width
    message.encoding = encoding
    message.is_bigendian = 0
    message.step = width * channels
    message.data = array.array("B", np.ascontiguousarray(pixels).tobytes())
    return message
