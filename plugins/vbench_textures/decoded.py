"""Decoded textures kept on disk, so a fresh process skips decoding the images again.

Decoding the 29 natural images (PNG, to gray, the central square) takes about half a
second, paid by every ``vbench run`` and every pool worker. The float32 result is stored
as ``.npy`` under ``<XDG_CACHE_HOME or ~/.cache>/vbench/textures``, named by the sha256
of the image file's bytes, Pillow's and NumPy's versions and :data:`FORMAT`: another
image, decoder or conversion gets another name, so nothing stale is ever read. The cache
is only a shortcut: a folder that cannot be written, or a file that cannot be read, falls
back to decoding.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Callable
from importlib import metadata
from pathlib import Path

import numpy as np

#: Bump when the conversion (to_gray, central_square) changes what a file decodes to.
FORMAT = "gray-float32-square-1"


def cache_folder() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vbench" / "textures"


def _key(data: bytes) -> str:
    digest = hashlib.sha256(data)
    for part in (FORMAT, metadata.version("pillow"), np.__version__):
        digest.update(b"\0" + part.encode())
    return digest.hexdigest()


def decoded(path: Path, decode: Callable[[Path], np.ndarray]) -> np.ndarray:
    """``decode(path)``, or the stored result of an earlier call on the same bytes."""
    try:
        stored = cache_folder() / f"{_key(path.read_bytes())}.npy"
    except OSError:  # unreadable: let decode say so
        return decode(path)
    try:
        kept: np.ndarray = np.load(stored, allow_pickle=False)
        if kept.dtype == np.float32 and kept.ndim == 2:
            return kept
    except (OSError, ValueError):
        pass
    pixels = decode(path)
    try:
        stored.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=stored.parent, suffix=".tmp", delete=False) as out:
            np.save(out, pixels, allow_pickle=False)
        os.replace(out.name, stored)  # whole or not at all, whoever writes it first
    except OSError:
        pass
    return pixels
