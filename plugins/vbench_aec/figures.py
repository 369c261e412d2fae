"""What the coder learned, as a picture: every basis, left and right halves side by side.

As Fig. 6 of the paper: each 128-vector basis is shown as its left 8x8 half next to its
right 8x8 half, gray = 0, each basis scaled to its own peak; the coarse and fine
dictionaries side by side.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

COLUMNS = 12
ZOOM = 4


def basis_tiles(dictionary: np.ndarray, patch: int, columns: int = COLUMNS) -> np.ndarray:
    """A gray mosaic (uint8) of the bases: each tile is [left | right], 1 px apart."""
    count = dictionary.shape[0]
    rows = -(-count // columns)
    tile_w, tile_h = 2 * patch + 1, patch
    mosaic = np.full((rows * (tile_h + 2) + 1, columns * (tile_w + 2) + 1), 40, np.uint8)
    for index, basis in enumerate(dictionary):
        peak = float(np.abs(basis).max()) or 1.0
        pixels = np.clip(128 + 127 * basis / peak, 0, 255).astype(np.uint8)
        left = pixels[:patch * patch].reshape(patch, patch)
        right = pixels[patch * patch:].reshape(patch, patch)
        r, c = divmod(index, columns)
        y, x = 1 + r * (tile_h + 2), 1 + c * (tile_w + 2)
        mosaic[y:y + patch, x:x + patch] = left
        mosaic[y:y + patch, x + patch + 1:x + 2 * patch + 1] = right
    return mosaic


def write_bases_image(path: Path, dictionaries: Sequence[tuple[str, np.ndarray]],
                      patch: int) -> None:
    """Write one PNG with each named dictionary's mosaic, side by side, titled."""
    mosaics = [basis_tiles(d, patch) for _, d in dictionaries]
    height = max(m.shape[0] for m in mosaics) * ZOOM + 20
    width = sum(m.shape[1] * ZOOM for m in mosaics) + 10 * (len(mosaics) + 1)
    canvas = Image.new("L", (width, height), 255)
    draw = ImageDraw.Draw(canvas)
    x = 10
    for (name, _), mosaic in zip(dictionaries, mosaics, strict=True):
        image = Image.fromarray(mosaic).resize(
            (mosaic.shape[1] * ZOOM, mosaic.shape[0] * ZOOM), Image.Resampling.NEAREST)
        canvas.paste(image, (x, 20))
        draw.text((x, 4), f"{name} scale: left | right half of each basis", fill=0)
        x += image.width + 10
    canvas.save(path)
