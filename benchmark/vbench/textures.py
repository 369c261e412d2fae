"""Texture sets as a scenario names them: ``"name"``, ``"name:argument"`` or a table."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vbench.api import TextureSet, TextureSetContext
from vbench.errors import ComponentError
from vbench.jobs import TextureSetChoice
from vbench.plugins import Registry
from vbench.schema import ComponentConfig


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
    return texture_set
