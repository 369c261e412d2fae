"""What a robot's eyes are shown, and who shows it: a fixed scene or an operator.

- :class:`Shown`: what the stimulus provider says is shown (its key, depth and since when);
- :func:`texture_key`: a texture named by its pixels, for a stimulus server;
- :class:`FixedStimulus`: a real scene at a measured depth; the protocol's textures and
  depths are ignored and every stimulus is scored against that depth;
- :class:`OperatorStimulus`: the terminal asks the operator to place stimulus k at d m
  and waits for Enter (or for the depth the operator measured).

A backend's own provider (a YARP port, a ROS 2 service) answers :meth:`show` the same way.
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import dataclass
from typing import Protocol, TextIO

import numpy as np

from vbench.api import ComponentError, Texture


@dataclass(frozen=True)
class Shown:
    """What the stimulus provider says it shows (key, depth, since when: its clock)."""

    key: str
    depth_m: float
    since_s: float


def texture_key(texture: Texture) -> str:
    """``name#digest``: the texture's name and the first 12 hex digits of its pixels' sha1."""
    pixels = np.ascontiguousarray(texture.pixels, dtype=np.float32)
    digest = hashlib.sha1(pixels.tobytes() + str(pixels.shape).encode()).hexdigest()[:12]
    name = "".join(ch if ch.isalnum() or ch in "-_.:/" else "_" for ch in texture.name)
    return f"{name or 'texture'}#{digest}"


class StimulusProvider(Protocol):
    def show(self, texture: Texture, depth_m: float) -> Shown: ...

    def close(self) -> None: ...


class FixedStimulus:
    """A scene that stays where it is, at a measured depth."""

    def __init__(self, depth_m: float) -> None:
        self.depth_m = depth_m

    def show(self, texture: Texture, depth_m: float) -> Shown:
        return Shown("fixed", self.depth_m, time.time())

    def close(self) -> None:
        pass


class OperatorStimulus:
    """Asks the operator (on ``out``) to place each stimulus; reads the answer from ``answers``.

    Enter: placed at the depth asked. A number: placed, at that measured depth (m).
    ``stop``: the run stops (a ComponentError). A stimulus already in place (the same
    texture at the same depth) is not asked for again.
    """

    def __init__(self, answers: TextIO, out: TextIO) -> None:
        self._answers, self._out = answers, out
        self._count = 0
        self._current: tuple[str, float] | None = None
        self._shown: Shown | None = None

    def show(self, texture: Texture, depth_m: float) -> Shown:
        wanted = (texture.name, round(float(depth_m), 3))
        if self._shown is not None and wanted == self._current:
            return self._shown
        self._count += 1
        prompt = (f"[icub operator] stimulus {self._count}: place the texture "
                  f"'{texture.name}' at {depth_m:.3f} m in front of the eyes, then press "
                  f"Enter (or type the depth you measured, in m; 'stop' ends the run): ")
        while True:
            self._out.write(prompt)
            self._out.flush()
            line = self._answers.readline()
            if not line:
                raise ComponentError(f"operator: no answer (the terminal closed) to "
                                     f"'place {texture.name} at {depth_m:.3f} m'")
            answer = line.strip()
            if answer.lower() in ("stop", "q", "quit"):
                raise ComponentError(f"operator: stopped the run at stimulus {self._count}")
            measured = self._depth(answer, depth_m)
            if measured is not None:
                break
            self._out.write(f"[icub operator] {answer!r} is not a depth in metres\n")
        self._current = wanted
        self._shown = Shown(texture.name, measured, time.time())
        return self._shown

    @staticmethod
    def _depth(answer: str, asked: float) -> float | None:
        if not answer:
            return asked
        try:
            value = float(answer)
        except ValueError:
            return None
        return value if math.isfinite(value) and 0.0 < value <= 100.0 else None

    def close(self) -> None:
        pass
