"""The robot's two camera ports, read into gray float32 frames with their timestamps."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from vbench.api import ComponentError
from vbench.imaging import to_gray
from vbench_icub.images import ImageReader

POLL_S = 0.001


@dataclass(frozen=True)
class Frame:
    pixels: np.ndarray  # (h, w, 3) uint8
    stamp_s: float


class StereoCameras:
    """Reads ``left`` and ``right`` through local ports; pairs frames by timestamp."""

    def __init__(self, yarp: Any, remotes: dict[str, str], local_prefix: str, carrier: str,
                 width: int, height: int) -> None:
        self._yarp = yarp
        self.remotes = remotes
        self._ports: dict[str, Any] = {}
        self._readers = {eye: ImageReader(yarp, port, width, height)
                         for eye, port in remotes.items()}
        self._latest: dict[str, Frame | None] = dict.fromkeys(remotes)
        try:
            for eye, remote in remotes.items():
                port = yarp.BufferedPortImageRgb()
                local = f"{local_prefix}/cam/{eye}:i"
                if not port.open(local):
                    raise ComponentError(f"cannot open the local port {local}")
                self._ports[eye] = port
                if not yarp.Network.connect(remote, local, carrier):
                    raise ComponentError(f"camera {remote}: cannot connect to it (is the "
                                         f"camera running? `yarp name list` shows its ports)")
        except BaseException:
            self.close()
            raise

    def _poll(self) -> None:
        stamp = self._yarp.Stamp()
        for eye, port in self._ports.items():
            image = port.read(False)
            if image is not None:
                port.getEnvelope(stamp)
                self._latest[eye] = Frame(self._readers[eye].to_array(image),
                                          float(stamp.getTime()))

    def pair_after(self, after_s: float, tolerance_s: float,
                   timeout_s: float) -> tuple[np.ndarray, np.ndarray]:
        """The first gray pair stamped after ``after_s``, within ``tolerance_s`` of each other."""
        deadline = time.monotonic() + timeout_s
        while True:
            self._poll()
            left, right = self._latest["left"], self._latest["right"]
            if (left is not None and right is not None and left.stamp_s > after_s
                    and right.stamp_s > after_s
                    and abs(left.stamp_s - right.stamp_s) <= tolerance_s):
                return to_gray(left.pixels), to_gray(right.pixels)
            if time.monotonic() > deadline:
                raise ComponentError(self._describe_stall(after_s, timeout_s))
            time.sleep(POLL_S)

    def _describe_stall(self, after_s: float, timeout_s: float) -> str:
        silent = []
        for eye, remote in self.remotes.items():
            frame = self._latest[eye]
            if self._ports[eye].getInputCount() == 0:
                silent.append(f"camera {remote} is disconnected")
            elif frame is None or frame.stamp_s <= after_s:
                age = "never sent a frame" if frame is None else (
                    f"last frame stamped {after_s - frame.stamp_s:.3f} s before the wanted time")
                silent.append(f"camera {remote} is silent or stale ({age})")
        if not silent:
            left, right = self._latest["left"], self._latest["right"]
            assert left is not None and right is not None
            silent.append(f"cameras {self.remotes['left']} and {self.remotes['right']} are out "
                          f"of step (stamps {left.stamp_s - right.stamp_s:+.4f} s apart)")
        return f"{'; '.join(silent)}: no stereo pair within {timeout_s:.2f} s"

    def close(self) -> None:
        for port in self._ports.values():
            port.interrupt()
            port.close()
        self._ports.clear()
