"""The stimulus port as a provider (:class:`PortStimulus`): the RPC port of
:mod:`vbench_icub.stimulus`, at which the simulated iCub renders the texture at the depth
asked. It answers :meth:`show` with what is shown (:class:`vbench_robotkit.stimuli.Shown`),
as the fixed and the operator's stimulus of :mod:`vbench_robotkit.stimuli` do.
"""

from __future__ import annotations

from typing import Any

from vbench.api import ComponentError, Texture
from vbench_icub import stimulus
from vbench_robotkit.stimuli import Shown, texture_key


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

    def show(self, texture: Texture, depth_m: float) -> Shown:
        key = texture_key(texture)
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

    def _show(self, key: str, depth_m: float) -> Shown | None:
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
