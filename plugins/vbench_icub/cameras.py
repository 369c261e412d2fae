"""The simulated iCub's eyes: a vbench backend rendering both cameras at the head's encoders.

Run by ``vbench icub sim`` as ``python -m vbench_icub.cameras``. It reads the head's
joints through ``remote_controlboard``, renders both eyes at the vergence joint's
encoder reading, and writes ``<robot>/cam/left`` and ``<robot>/cam/right`` (RGB)
stamped with the encoder reading's timestamp: a frame stamped t shows the head as it
was at t. It serves the stimulus port (:mod:`vbench_icub.stimulus`) too.
"""

from __future__ import annotations

import argparse
import faulthandler
import json
import signal
import sys
import threading
import time
from collections.abc import Sequence
from types import FrameType
from typing import Any

import numpy as np

from vbench.api import Backend, ComponentError, Texture
from vbench.components import build_backend
from vbench_icub import stimulus, yarp_env
from vbench_icub.head import Head
from vbench_icub.images import ImageWriter, gray_to_rgb8
from vbench_robotkit.stimuli import Shown

VERGENCE_JOINT = 5
POLL_S = 0.001  # how often the encoders are looked at
STALL_DUMP_S = 5.0


class StimulusServer:
    """Answers the stimulus port's requests (in a thread of its own)."""

    def __init__(self, yarp: Any, name: str, backend: Backend, lock: threading.Lock) -> None:
        self._yarp, self._backend, self._lock = yarp, backend, lock
        self._textures: dict[str, Texture] = {}
        self.shown: Shown | None = None
        self._port = yarp.RpcServer()
        if not self._port.open(name):
            raise RuntimeError(f"cannot open the stimulus port {name}")
        self._thread = threading.Thread(target=self._serve, name="stimulus", daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while True:
            request, reply = self._yarp.Bottle(), self._yarp.Bottle()
            if not self._port.read(request, True):
                return  # interrupted: closing
            try:
                self._answer(request, reply)
            except Exception as exc:  # a bad request must not stop the server
                reply.clear()
                reply.addString("fail")
                reply.addString(f"{type(exc).__name__}: {exc}")
            self._port.reply(reply)

    def _answer(self, request: Any, reply: Any) -> None:
        verb = request.get(0).asString()
        if verb == "load" and request.size() == 4:
            key = request.get(1).asString()
            pixels = stimulus.decode_pixels(request.get(2).asInt32(), request.get(3).asString())
            self._textures[key] = Texture(key.split("#")[0], pixels)
            reply.addString("loaded")
            reply.addString(key)
        elif verb == "show" and request.size() == 3:
            key, depth = request.get(1).asString(), request.get(2).asFloat64()
            texture = self._textures.get(key)
            if texture is None:
                reply.addString("unknown")
                reply.addString(key)
                return
            with self._lock:
                self._backend.set_stimulus(texture, depth)
                self.shown = Shown(key, self._backend.depth_m, float(self._yarp.now()))
            self._add_shown(reply)
        elif verb == "status":
            if self.shown is None:
                reply.addString("none")
            else:
                self._add_shown(reply)
        else:
            reply.addString("fail")
            reply.addString(f"unknown request {request.toString()!r}: show KEY DEPTH, "
                            f"load KEY SIZE PIXELS or status")

    def _add_shown(self, reply: Any) -> None:
        assert self.shown is not None
        reply.addString("shown")
        reply.addString(self.shown.key)
        reply.addFloat64(self.shown.depth_m)
        reply.addFloat64(self.shown.since_s)

    def close(self) -> None:
        self._port.interrupt()
        self._thread.join(2.0)
        self._port.close()


class CameraFeeder:
    """Renders both eyes at the head's encoders and writes them to the camera ports."""

    def __init__(self, yarp: Any, head: Head, backend: Backend, robot: str, fps: float,
                 stimulus_port: str) -> None:
        self._yarp, self.head, self._backend, self._period = yarp, head, backend, 1.0 / fps
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._warned: set[str] = set()
        camera = backend.camera
        self._ports: dict[str, Any] = {}
        self._writers: dict[str, ImageWriter] = {}
        for eye in ("left", "right"):
            port = yarp.BufferedPortImageRgb()
            name = f"{robot}/cam/{eye}"
            if not port.open(name):
                raise RuntimeError(f"cannot open the camera port {name}")
            self._ports[eye] = port
            self._writers[eye] = ImageWriter(yarp, port, camera.width, camera.height)
        self._blank = np.full((camera.height, camera.width, 3), 128, dtype=np.uint8)
        self._warm_up()
        self.server = StimulusServer(yarp, stimulus_port, backend, self._lock)

    def _warm_up(self) -> None:
        """Render once, so that the first stimulus does not wait for a JIT compilation."""
        noise = np.random.default_rng(0).random((64, 64)).astype(np.float32)
        self._backend.set_stimulus(Texture("warm-up", noise), 1.0)
        for eye in ("left", "right"):
            self._backend.render(eye, self._backend.camera.sensor)

    def stop(self) -> None:
        self._stop.set()

    def run(self) -> None:
        """Publish a stereo pair for each new encoder reading as it comes (at most ``fps``)."""
        last_stamp, last_publish = -1.0, -1.0
        while not self._stop.is_set():
            # a loop stuck this long dumps every thread's stack into the log
            faulthandler.dump_traceback_later(STALL_DUMP_S, exit=False)
            try:
                vergence, stamp = self.head.encoder(VERGENCE_JOINT)
            except ComponentError as exc:  # the head is gone: publish nothing, say it once
                self._warn("head", str(exc))
                self._stop.wait(self._period)
                continue
            shown = self.server.shown
            now = time.monotonic()
            if (stamp > last_stamp and now - last_publish >= self._period
                    and (shown is None or stamp >= shown.since_s)):
                self._publish(vergence, stamp, shown is not None)
                last_stamp, last_publish = stamp, now
            self._stop.wait(POLL_S)
        faulthandler.cancel_dump_traceback_later()

    def _publish(self, vergence: float, stamp: float, has_stimulus: bool) -> None:
        low, high = self._backend.vergence_limits
        if not low <= vergence <= high:
            self._warn("limits", f"the head's vergence {vergence:.2f} is outside what the "
                       f"renderer shows ({low}, {high}): rendering it clipped")
        images: dict[str, np.ndarray] = {}
        with self._lock:
            if has_stimulus:
                self._backend.set_vergence(vergence)
                sensor = self._backend.camera.sensor
                images = {eye: gray_to_rgb8(self._backend.render(eye, sensor))
                          for eye in ("left", "right")}
        for eye in ("left", "right"):
            self._writers[eye].write(images.get(eye, self._blank), stamp)

    def _warn(self, key: str, message: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            print(f"vbench icub cameras: {message}", file=sys.stderr, flush=True)

    def close(self) -> None:
        self.server.close()
        for port in self._ports.values():
            port.close()
        self.head.close()
        self._backend.close()


def _build_renderer(name: str, params: dict[str, Any],
                    vergence_range: tuple[float, float]) -> Backend:
    """The backend ``name``, showing the head's whole vergence range where it can.

    A backend with ``vergence_min_deg`` / ``vergence_max_deg`` parameters (planar,
    mujoco, ...) gets the head's limits unless ``params`` sets them; one without is
    built with ``params`` alone (and the head's vergence is clipped to its own range).
    """
    low, high = vergence_range
    try:
        return build_backend(name, {"vergence_min_deg": low, "vergence_max_deg": high,
                                    **params})
    except ComponentError:
        return build_backend(name, params)


def _open_head(yarp: Any, remote: str, local: str, timeout_s: float = 20.0) -> Head:
    """The head, once its yarpdev is up (waits for it)."""
    deadline = time.monotonic() + timeout_s
    while not all(yarp.Network.exists(f"{remote}/{port}", True)
                  for port in ("rpc:i", "command:i", "stateExt:o")):
        if time.monotonic() > deadline:
            raise RuntimeError(f"the head {remote} did not come up in {timeout_s:.0f} s")
        time.sleep(0.05)
    return Head(yarp, remote, local)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m vbench_icub.cameras",
                                     description=__doc__.splitlines()[0] if __doc__ else "")
    parser.add_argument("--robot", default="/icubSim")
    parser.add_argument("--backend", default="planar")
    parser.add_argument("--backend-params", default="{}", help="JSON object")
    parser.add_argument("--fps", type=float, default=100.0)
    parser.add_argument("--stimulus-port", default=stimulus.DEFAULT_PORT)
    args = parser.parse_args(argv)

    if args.backend == "icub":
        parser.error("the simulated iCub cannot render its cameras with the icub backend "
                     "itself: pick a simulator (e.g. planar)")
    yarp = yarp_env.import_yarp()
    yarp.Network.init()
    head = _open_head(yarp, f"{args.robot}/head", f"/vbench/sim{args.robot}/cameras/head")
    backend = _build_renderer(args.backend, json.loads(args.backend_params),
                              head.limits(VERGENCE_JOINT))
    feeder = CameraFeeder(yarp, head, backend, args.robot, args.fps, args.stimulus_port)

    def on_signal(signum: int, frame: FrameType | None) -> None:
        feeder.stop()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    try:
        feeder.run()
    finally:
        feeder.close()
        yarp.Network.fini()
    return 0


if __name__ == "__main__":
    sys.exit(main())
