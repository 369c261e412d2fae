"""Headless OpenGL for MuJoCo: the environment it needs, and a probe in a subprocess.

A missing or broken EGL stack can crash the process that creates the context (a
segfault in the driver) or hang it; the probe makes the first context in a child
process, with a timeout, so that the backend can report a clear error instead.
"""

from __future__ import annotations

import os
import subprocess
import sys

from vbench.api import ComponentError

APT_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1"
PIP_HINT = "install the mujoco extra: pip install 'vbench[mujoco]'"

_PROBE = """
import mujoco
context = mujoco.GLContext(16, 16)
context.make_current()
model = mujoco.MjModel.from_xml_string(
    '<mujoco><worldbody><geom size="0.1"/><camera name="c" pos="0 0 1"/></worldbody></mujoco>')
data = mujoco.MjData(model)
mujoco.mj_forward(model, data)
render = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, render)
render.free()
context.free()
print("ok")
"""

_probed: dict[str, str | None] = {}


def configure_environment(gl: str, render_threads: int | None) -> None:
    """Choose MuJoCo's GL platform and llvmpipe's threads, before mujoco is imported.

    ``MUJOCO_GL`` already in the environment wins (mujoco reads it at import). So does
    ``LP_NUM_THREADS``; otherwise it is set to ``render_threads`` (Mesa's software
    rasterizer reads it when the first context is made): 1 by default, one thread per
    worker process, since vbench runs one job per core.
    """
    if "mujoco" not in sys.modules:
        os.environ.setdefault("MUJOCO_GL", gl)
        if gl == "egl":
            os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    if render_threads is not None:
        os.environ.setdefault("LP_NUM_THREADS", str(render_threads))


def probe(timeout_s: float) -> None:
    """Make a GL context in a child process; raise a ComponentError if that fails."""
    platform = os.environ.get("MUJOCO_GL", "egl")
    if platform not in _probed:
        _probed[platform] = run_probe(platform, timeout_s)
    error = _probed[platform]
    if error is not None:
        raise ComponentError(error)


def run_probe(platform: str, timeout_s: float) -> str | None:
    """Make a context on ``platform`` in a child process: None, or what went wrong."""
    hint = (f"mujoco backend: cannot create a headless OpenGL context (MUJOCO_GL={platform}). "
            f"On Debian/Ubuntu install the EGL/Mesa stack: apt-get install {APT_PACKAGES}")
    try:
        result = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                                timeout=timeout_s, check=False,
                                env={**os.environ, "MUJOCO_GL": platform})
    except subprocess.TimeoutExpired:
        return f"{hint} (the probe hung for {timeout_s:g} s)"
    if result.returncode == 0 and result.stdout.strip().endswith("ok"):
        return None
    if "No module named 'mujoco'" in result.stderr:
        return f"mujoco backend: the mujoco package is not installed: {PIP_HINT}"
    detail = (result.stderr.strip().splitlines() or [f"exit code {result.returncode}"])[-1]
    return f"{hint} ({detail})"


#: glGetString's names: GL_VENDOR, GL_RENDERER, GL_VERSION.
GL_STRINGS = {"gl_vendor": 0x1F00, "gl_renderer": 0x1F01, "gl_version": 0x1F02}


def gl_strings() -> dict[str, str]:
    """The current context's vendor, renderer and version (llvmpipe: software GL), from
    the GL library the context was made with; empty if none answers."""
    import ctypes

    for name in ("libOpenGL.so.0", "libGL.so.1"):
        try:
            library = ctypes.CDLL(name)
        except OSError:
            continue
        library.glGetString.restype = ctypes.c_char_p
        library.glGetString.argtypes = [ctypes.c_uint]
        found = {key: library.glGetString(code) for key, code in GL_STRINGS.items()}
        if all(found.values()):
            return {key: value.decode("utf-8", "replace") for key, value in found.items()}
    return {}
