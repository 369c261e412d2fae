"""The OpenGL renderer of this machine, for the provenance of runs that render with GL."""

from __future__ import annotations

import importlib
import os


def gl_renderer() -> str | None:
    """``GL_VENDOR GL_RENDERER (GL_VERSION)`` of a headless context as MuJoCo makes one
    (``MUJOCO_GL``, default EGL); None when there is no such context here."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        mujoco = importlib.import_module("mujoco")
        gl = importlib.import_module("OpenGL.GL")
        context = mujoco.GLContext(16, 16)
        context.make_current()
        try:
            parts = [gl.glGetString(name) for name in (gl.GL_VENDOR, gl.GL_RENDERER,
                                                        gl.GL_VERSION)]
        finally:
            context.free()
    except Exception:  # no MuJoCo, no PyOpenGL, no display or EGL device: nothing to say
        return None
    vendor, renderer, version = (part.decode() if isinstance(part, bytes) else str(part)
                                 for part in parts)
    return f"{vendor} {renderer} ({version})"
