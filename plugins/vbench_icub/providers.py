"""Who shows the stimulus to the robot's eyes: the stimulus port, a fixed scene, an operator.

- :class:`PortStimulus`: the RPC port of :mod:`vbench_icub.stimulus` (the simulated
  iCub renders the texture at the depth asked);
- :class:`FixedStimulus`: a real scene at a measured depth; the protocol's textures and
  depths are ignored and every stimulus is scored against that depth;
- :class:`OperatorStimulus`: the terminal asks the operator to place stimulus k at d m
  and waits for Enter (or for the depth the operator measured).

Each answers :meth:`show` with what is shown (:class:`vbench_icub.stimulus.Shown`).
"""

from __future__ import annotations

import math
import time
from typing import Any, Protocol, TextIO

from vbench.api import ComponentError, Texture
from vbench_icub import stimulus


class StimulusProvider(Protocol):
    def show(self, texture: Texture, depth_m: float) -> stimulus.Shown: ...

    def close(self) -> None: ...


class PortStimulus:
    """The stimulus port: textures are loaded once (keyed by their pixels), then shown."""

    def __init__(self, yarp: Any, remote: str, local: str, timeout_s: float) -> None:
        self._yarp, self.remote = yarp, remote
        self._loaded: set[str] = set()
        self._port = yarp.Port()
        self._port.setTimeout(timeout_s)
        if not self._port.open(local):
            raise ComponentError(f"cannot open the local port {local}")
        if not yarp.Network.connect(local, remote):
            self._port.close()
            raise ComponentError(f"stimulus port {remote}: cannot connect to it (is "
                                 f"`vbench icub sim` running? with a real scene use "
                                 f"stimulus = 'fixed' or 'operator')")

    def show(self, texture: Texture, depth_m: float) -> stimulus.Shown:
        key = stimulus.texture_key(texture)
        if key not in self._loaded:
            shown = self._show(key, depth_m)
            if shown is None:
                self._ask(stimulus.load_request(self._yarp, key, texture.pixels), "loaded")
        self._loaded.add(key)
        shown = self._show(key, depth_m)
        if shown is None:
            raise ComponentError(f"stimulus port {self.remote}: forgot the texture {key} it "
                                 f"just loaded")
        return shown

    def _show(self, key: str, depth_m: float) -> stimulus.Shown | None:
        reply = self._ask(stimulus.show_request(self._yarp, key, depth_m), "shown", "unknown")
        return stimulus.parse_shown(reply)

    def _ask(self, request: Any, *expected: str) -> Any:
        reply = self._yarp.Bottle()
        if not self._port.write(request, reply) or reply.size() == 0:
            raise ComponentError(f"stimulus port {self.remote} does not answer")
        if reply.get(0).asString() not in expected:
            raise ComponentError(f"stimulus port {self.remote} answered {reply.toString()!r} "
                                 f"to {request.get(0).asString()!r}")
        return reply

    def close(self) -> None:
        self._port.close()


class FixedStimulus:
    """A scene that stays where it is, at a measured depth."""

    def __init__(self, depth_m: float) -> None:
        self.depth_m = depth_m

    def show(self, texture: Texture, depth_m: float) -> stimulus.Shown:
        return stimulus.Shown("fixed", self.depth_m, time.time())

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
        self._shown: stimulus.Shown | None = None

    def show(self, texture: Texture, depth_m: float) -> stimulus.Shown:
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
        self._shown = stimulus.Shown(texture.name, measured, time.time())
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
