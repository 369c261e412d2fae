"""Texture sets as a scenario names them: ``"name"``, ``"name:argument"`` or a table."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vbench.api import TextureSet, TextureSetContext
from vbench.errors import ComponentError
from vbench.jobs import TextureSetChoice
from vbench.plugins import Registry
from vbench.schema import ComponentConfig

#: The side of the widest window a shipped controller looks at (the AEC's coarse scale): a
#: smaller texture would only be magnified.
MIN_TEXTURE_PX = 128
#: The least standard deviation of gray levels that counts as contrast.
MIN_CONTRAST = 1e-3


def texture_choice(registry: Registry, value: str | ComponentConfig | Mapping[str, Any],
                   location: str) -> TextureSetChoice:
    """The texture set a scenario names, its parameters validated by its plugin.

    ``"name:VALUE"`` sets the parameter its registration names as the argument.
    """
    if isinstance(value, str):
        name, colon, argument = value.partition(":")
        spec = registry.get("texture_set", name)
        raw: dict[str, Any] = {}
        if colon:
            if spec.argument is None:
                raise ComponentError(f"texture set '{name}' takes no argument (got "
                                     f"'{value}')")
            raw[spec.argument] = argument
    else:
        config = value if isinstance(value, ComponentConfig) else ComponentConfig(**value)
        name, raw = config.name, dict(config.params)
        spec = registry.get("texture_set", name)
    params = spec.parse(raw, f"{location}.params")
    return TextureSetChoice(name, params, spec.argument)


def load_texture_set(registry: Registry,
                     choice: TextureSetChoice | str | Mapping[str, Any]) -> TextureSet:
    """Build the chosen (or named) texture set; an empty one is an error."""
    if not isinstance(choice, TextureSetChoice):
        choice = texture_choice(registry, choice, "textures")
    spec = registry.get("texture_set", choice.name)
    texture_set = spec.build(choice.params, TextureSetContext(choice.reference))
    if not isinstance(texture_set, TextureSet) or len(texture_set) == 0:
        raise ComponentError(f"texture set '{choice.reference}' is empty")
    for texture in texture_set.textures:
        problem = texture_problem(texture.pixels)
        if problem:
            raise ComponentError(f"texture set '{choice.reference}': {texture.name}: {problem}")
    return texture_set


def texture_problem(pixels: np.ndarray) -> str | None:
    """Why an image cannot be a stimulus (None if it can)."""
    if pixels.ndim != 2 or pixels.shape[0] != pixels.shape[1]:
        return f"not a square gray image (shape {pixels.shape})"
    if pixels.shape[0] < MIN_TEXTURE_PX:
        return (f"{pixels.shape[0]} px on a side, smaller than the widest window a controller "
                f"looks at ({MIN_TEXTURE_PX} px)")
    if float(np.std(pixels)) < MIN_CONTRAST:
        return "no contrast (a constant image): nothing to verge on"
    return None
