"""Texture sets: natural images shipped in the ``mvtb-data`` package, or a folder of your own."""

from __future__ import annotations

from vbench import hookimpl
from vbench_textures.sets import (
    folder_set,
    natural_holdout_set,
    natural_set,
    natural_textured_set,
)

__all__ = ["folder_set", "natural_holdout_set", "natural_set", "natural_textured_set"]


@hookimpl
def vbench_register_texture_sets(register):  # type: ignore[no-untyped-def]
    register("natural", natural_set,
             description="24 natural photographs (20 campus + 4 flower beds) from mvtb-data")
    register("natural-textured", natural_textured_set,
             description="'natural' without the 5 campus photographs the AEC finds hardest "
                         "(periodic facades, dark foliage): 19")
    register("natural-holdout", natural_holdout_set,
             description="5 held-out campus photographs from mvtb-data (disjoint from 'natural')")
    register("folder", folder_set,
             description="every PNG/JPEG/TIFF image in a folder: 'folder:/path/to/images'")
