"""Texture sets: natural images shipped in the ``mvtb-data`` package, or a folder of your own."""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import NoParams, TextureSetRegistrar
from vbench_textures.sets import (
    FolderParams,
    folder_set,
    natural_holdout_set,
    natural_set,
    natural_textured_set,
)

__all__ = ["FolderParams", "folder_set", "natural_holdout_set", "natural_set",
           "natural_textured_set"]


@hookimpl
def vbench_register_texture_sets(register: TextureSetRegistrar) -> None:
    register("natural", natural_set, params=NoParams,
             description="24 natural photographs (20 campus + 4 flower beds) from mvtb-data")
    register("natural-textured", natural_textured_set, params=NoParams,
             description="'natural' without the 5 campus photographs the AEC finds hardest "
                         "(periodic facades, dark foliage): 19")
    register("natural-holdout", natural_holdout_set, params=NoParams,
             description="5 held-out campus photographs from mvtb-data (disjoint from 'natural')")
    register("folder", folder_set, params=FolderParams, argument="path",
             description="every PNG/JPEG/TIFF image in a folder: 'folder:/path/to/images'")
