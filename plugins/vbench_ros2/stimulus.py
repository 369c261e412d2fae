"""The sim's stimulus topics: show a texture at a depth, answered with what is shown.

``NAME/request`` (sensor_msgs/Image, 32FC1): the texture's pixels, or none (0 x 0) when
the sim had it already; ``header.frame_id`` holds the request as JSON (``id``, ``key``,
``depth_m``). ``NAME/shown`` (std_msgs/String, JSON): the reply to request ``id``:
``status`` is ``shown`` (with ``depth_m`` and ``since_s``, the sim's clock when it took
effect: frames stamped after it show it), ``unknown`` (no pixels came and the sim lacks
the texture: send them) or ``fail`` (with ``message``). Both are reliable.
"""

from __future__ import annotations

import array
import json
from dataclasses import asdict, dataclass
from typing import Any, Literal

import numpy as np

from vbench.api import Texture

REQUEST, SHOWN = "request", "shown"
REPLY_DEPTH = 10  # the reliable history of both topics


@dataclass(frozen=True)
class StimulusRequest:
    id: int
    key: str
    depth_m: float

    def message(self, ros: Any, pixels: np.ndarray | None) -> Any:
        """The request as an Image: the pixels (float32) or none."""
        image = ros.Image()
        image.header.frame_id = json.dumps(asdict(self))
        image.encoding = "32FC1"
        if pixels is not None:
            values = np.ascontiguousarray(pixels, dtype=np.float32)
            image.height, image.width = values.shape
            image.step = values.shape[1] * 4
            image.data = array.array("B", values.tobytes())
        return image

    @staticmethod
    def parse(image: Any) -> tuple[StimulusRequest, np.ndarray | None]:
        fields = json.loads(image.header.frame_id)
        request = StimulusRequest(int(fields["id"]), str(fields["key"]),
                                  float(fields["depth_m"]))
        if image.width == 0 or image.height == 0:
            return request, None
        values = np.frombuffer(image.data, dtype=np.float32)
        return request, values.reshape(image.height, image.width).copy()


@dataclass(frozen=True)
class StimulusReply:
    id: int
    key: str
    status: Literal["shown", "unknown", "fail"]
    depth_m: float = 0.0
    since_s: float = 0.0
    message: str = ""

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @staticmethod
    def from_json(text: str) -> StimulusReply:
        fields = json.loads(text)
        return StimulusReply(int(fields["id"]), str(fields["key"]), fields["status"],
                             float(fields["depth_m"]), float(fields["since_s"]),
                             str(fields["message"]))


def texture_of(key: str, pixels: np.ndarray) -> Texture:
    return Texture(key.split("#")[0], pixels)
