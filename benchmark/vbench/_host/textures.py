"""Texture sets as a scenario names them: ``"name"``, ``"name:argument"`` or a table, and
as a scene's objects name them (``"name[INDEX]"``), from the registry a job uses."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vbench._engine.jobs import TextureSetChoice
from vbench._engine.schema import ComponentConfig
from vbench._host.plugins import Registry
from vbench.api import Params, TextureResolver, TextureSet, TextureSetContext
from vbench.errors import ComponentError
from vbench.scene import SCENE_PARAM, Scene, texture_set_name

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


def texture_resolver(registry: Registry) -> TextureResolver:
    """``BackendContext.textures``: the sets of ``registry`` by reference, each built once."""
    built: dict[str, TextureSet] = {}

    def resolve(reference: str) -> TextureSet:
        if reference not in built:
            built[reference] = load_texture_set(registry, reference)
        return built[reference]

    return resolve


def scene_set_problems(registry: Registry, params: Params, location: str) -> list[str]:
    """``"LOCATION.params.scene.objects.N.texture: unknown texture set ..."`` (with a
    did-you-mean and what is available) for each set a backend's scene names that
    ``registry`` lacks; none for a backend without a scene."""
    scene = getattr(params, SCENE_PARAM, None)
    if not isinstance(scene, Scene):
        return []
    problems = []
    for index, item in enumerate(scene.objects):
        name = texture_set_name(item.texture)
        if name is None:
            continue
        try:
            registry.get("texture_set", name)
        except ComponentError as exc:
            problems.append(f"{location}.params.{SCENE_PARAM}.objects.{index}.texture: {exc}")
    return problems
