"""Stereo pairs from the two image topics: both stamped after a moment, close together."""

from __future__ import annotations

import time

import numpy as np

from vbench.api import ComponentError
from vbench_ros2.images import to_gray_frame
from vbench_ros2.link import HeadLink


def pair_after(link: HeadLink, after_s: float, tolerance_s: float, timeout_s: float,
               width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """The first gray pair stamped after ``after_s`` within ``tolerance_s`` of each other."""
    def ready() -> bool:
        left, right = link.frames["left"], link.frames["right"]
        return (left is not None and right is not None and left.stamp_s > after_s
                and right.stamp_s > after_s and abs(left.stamp_s - right.stamp_s) <= tolerance_s)
    if not link.wait(ready, timeout_s):
        raise ComponentError(_describe_stall(link, after_s, timeout_s))
    left, right = link.frames["left"], link.frames["right"]
    assert left is not None and right is not None
    return (to_gray_frame(left.message, link.topics["left"], width, height),
            to_gray_frame(right.message, link.topics["right"], width, height))


def _describe_stall(link: HeadLink, after_s: float, timeout_s: float) -> str:
    silent = []
    now = time.monotonic()
    for eye, topic in link.topics.items():
        frame = link.frames[eye]
        if frame is None:
            silent.append(f"camera {topic} never sent an image")
        elif frame.stamp_s <= after_s:
            silent.append(f"camera {topic} is silent or stale (its last image came "
                          f"{now - frame.received_s:.2f} s ago, stamped "
                          f"{after_s - frame.stamp_s:.3f} s before the wanted time)")
    if not silent:
        left, right = link.frames["left"], link.frames["right"]
        assert left is not None and right is not None
        silent.append(f"cameras {link.topics['left']} and {link.topics['right']} are out of "
                      f"step (stamps {left.stamp_s - right.stamp_s:+.4f} s apart)")
    return f"{'; '.join(silent)}: no stereo pair within {timeout_s:.2f} s"
