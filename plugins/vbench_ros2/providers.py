"""The stimulus shown to the head: the sim's stimulus topics, or robotkit's fixed and operator.

:class:`TopicStimulus` asks ``vbench ros2 sim`` (:mod:`vbench_ros2.stimulus`): the
pixels go once per texture (again if the sim answers ``unknown``, e.g. restarted).
"""

from __future__ import annotations

import itertools

from vbench.api import ComponentError, Texture
from vbench_robotkit.stimuli import Shown, texture_key
from vbench_ros2.link import HeadLink
from vbench_ros2.stimulus import REQUEST, StimulusReply, StimulusRequest


class TopicStimulus:
    """Shows textures through the sim's request topic; waits for its reply."""

    def __init__(self, link: HeadLink, topic: str, timeout_s: float) -> None:
        self.link, self.topic, self.timeout_s = link, topic, timeout_s
        self._ids = itertools.count(1)
        self._loaded: set[str] = set()
        request = f"{topic}/{REQUEST}"
        if not link.wait(lambda: link.subscribers(request) > 0, timeout_s):
            raise ComponentError(f"stimulus topic {request}: nobody listens (is `vbench ros2 "
                                 f"sim` running on {link.describe()}? with a real scene use "
                                 f"stimulus = 'fixed' or 'operator')")

    def show(self, texture: Texture, depth_m: float) -> Shown:
        key = texture_key(texture)
        reply = self._ask(key, depth_m, None if key in self._loaded else texture)
        if reply.status == "unknown":
            reply = self._ask(key, depth_m, texture)
        if reply.status != "shown":
            raise ComponentError(f"stimulus topic {self.topic}: {reply.status} "
                                 f"{reply.message}".rstrip())
        self._loaded.add(key)
        return Shown(key, reply.depth_m, reply.since_s)

    def _ask(self, key: str, depth_m: float, texture: Texture | None) -> StimulusReply:
        request = StimulusRequest(next(self._ids), key, float(depth_m))
        pixels = None if texture is None else texture.pixels
        self.link.requests.publish(request.message(self.link.ros, pixels))
        if not self.link.wait(lambda: self.link.has_reply(request.id), self.timeout_s):
            raise ComponentError(f"stimulus topic {self.topic}: no answer to request "
                                 f"{request.id} in {self.timeout_s:.2f} s")
        reply = self.link.take_reply(request.id)
        assert reply is not None
        return reply

    def close(self) -> None:
        pass
