"""Loading texture sets: gray, float32, central square crop (the stimulus is a square).

The natural sets come from the PyPI package ``mvtb-data`` (Peter Corke's Machine Vision
Toolbox data, MIT licence): its ``campus`` photographs and their ``campus/holdout``
split, plus four richly textured flower-bed photographs. They are read from the
installed package, offline.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError
from pydantic import Field

from vbench.api import ComponentError, NoParams, Params, Texture, TextureSet, TextureSetContext
from vbench.imaging import central_square, to_gray
from vbench_textures.decoded import decoded

#: The four flower images added to the 20 campus images to make the paper's 24.
FLOWER_IMAGES = ("flowers1.png", "flowers2.png", "flowers3.png", "flowers8.png")

#: The five campus photographs on which the control AEC fails most often (14-22% of their
#: training stimuli end more than 1 deg off, against 2.5-8.5% for the others): facades
#: with periodic windows and columns, and dark foliage.
HARD_CAMPUS_IMAGES = ("P1070493.png", "P1070494.png", "P1070496.png", "P1070498.png",
                      "P1070515.png")

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")


def _mvtb_images() -> Path:
    try:
        root = resources.files("mvtbdata") / "images"
    except ModuleNotFoundError as exc:
        raise ComponentError("texture sets 'natural*' need the package mvtb-data "
                             "(pip install mvtb-data)") from exc
    return Path(str(root))


def decode_texture(path: Path) -> np.ndarray:
    """One image file as the central square of its gray levels (float32)."""
    try:
        with Image.open(path) as image:
            pixels = np.asarray(image.convert("RGB"))
    except FileNotFoundError as exc:
        raise ComponentError(f"texture file not found: {path}") from exc
    except (UnidentifiedImageError, OSError) as exc:
        raise ComponentError(f"cannot read texture image {path}: {exc}") from exc
    return np.ascontiguousarray(central_square(to_gray(pixels)))


def load_texture(path: Path, name: str | None = None) -> Texture:
    """Read one image file as a square gray float32 texture (decoded once per machine)."""
    square = decoded(path, decode_texture)
    square.setflags(write=False)
    return Texture(name=name or path.stem, pixels=square)


@lru_cache(maxsize=8)
def _load_files(paths: tuple[Path, ...], prefix: str) -> tuple[Texture, ...]:
    return tuple(load_texture(path, f"{prefix}/{path.name}") for path in paths)


class FolderParams(Params):
    """Where the images are."""

    path: str = Field(..., min_length=1, description="a folder of PNG/JPEG/TIFF/BMP images",
                      examples=["/data/my-images"])


def natural_set(params: NoParams, context: TextureSetContext) -> TextureSet:
    """The training set: 20 campus photographs and 4 flower-bed photographs (24)."""
    root = _mvtb_images()
    paths = sorted((root / "campus").glob("*.png")) + [root / name for name in FLOWER_IMAGES]
    return TextureSet("natural", _load_files(tuple(paths), "mvtb"),
                      source="mvtb-data: images/campus/*.png + 4 of images/flowers*.png")


def natural_textured_set(params: NoParams, context: TextureSetContext) -> TextureSet:
    """``natural`` without the five campus photographs the AEC finds hardest (19)."""
    root = _mvtb_images()
    everything = sorted((root / "campus").glob("*.png"))
    missing = set(HARD_CAMPUS_IMAGES) - {p.name for p in everything}
    if missing:
        raise ComponentError(f"texture set 'natural-textured': mvtb-data has no "
                             f"{', '.join(sorted(missing))} to leave out")
    campus = [p for p in everything if p.name not in HARD_CAMPUS_IMAGES]
    paths = campus + [root / name for name in FLOWER_IMAGES]
    return TextureSet("natural-textured", _load_files(tuple(paths), "mvtb"),
                      source="mvtb-data: images/campus/*.png but "
                             f"{', '.join(HARD_CAMPUS_IMAGES)} + 4 of images/flowers*.png")


def natural_holdout_set(params: NoParams, context: TextureSetContext) -> TextureSet:
    """The test set: the 5 held-out campus photographs."""
    paths = sorted((_mvtb_images() / "campus" / "holdout").glob("*.png"))
    return TextureSet("natural-holdout", _load_files(tuple(paths), "mvtb-holdout"),
                      source="mvtb-data: images/campus/holdout/*.png")


def folder_set(params: FolderParams, context: TextureSetContext) -> TextureSet:
    """Every image in a folder, sorted by file name."""
    folder = Path(params.path).expanduser()
    if not folder.is_dir():
        raise ComponentError(f"texture folder not found: {folder}")
    paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
    if not paths:
        raise ComponentError(f"texture folder {folder} holds no images "
                             f"({', '.join(IMAGE_SUFFIXES)})")
    return TextureSet(f"folder:{folder}", _load_files(tuple(paths), str(folder.resolve())),
                      source=str(folder.resolve()))
