"""Files a component starts from (``StartsFrom`` fields): checked, expanded, or dropped.

One mechanism for every kind of component: at validation the core checks that each
such file exists for every seed; when it builds a job the component gets the path with
``{seed}`` expanded; when it rebuilds a finished run to load that run's stored state,
the field is None, so the component starts from nothing it would not use.
"""

from __future__ import annotations

from pathlib import Path

from vbench.api import Params, StartsFrom
from vbench.api.params import marked_fields

SEED_PLACEHOLDER = "{seed}"


def start_fields(model: type[Params]) -> list[str]:
    """The names of the fields marked :class:`vbench.api.StartsFrom`."""
    return marked_fields(model, StartsFrom)


def expand(path: str, seed_index: int) -> str:
    return path.replace(SEED_PLACEHOLDER, str(seed_index))


def for_seed(params: Params, seed_index: int) -> Params:
    """``params`` with ``{seed}`` expanded in every start file."""
    update = {name: expand(value, seed_index) for name in start_fields(type(params))
              if isinstance(value := getattr(params, name), str)}
    return params.model_copy(update=update) if update else params


def without_start(params: Params) -> Params:
    """``params`` with every start file dropped (a stored state is loaded instead)."""
    update = {name: None for name in start_fields(type(params))
              if getattr(params, name) is not None}
    return params.model_copy(update=update) if update else params


def missing(params: Params, seeds: int) -> list[tuple[str, str]]:
    """(field, expanded path) of every start file that does not exist, for seeds 0..n-1."""
    out = []
    for name in start_fields(type(params)):
        value = getattr(params, name)
        if not isinstance(value, str):
            continue
        indices = range(seeds) if SEED_PLACEHOLDER in value else range(1)
        for index in indices:
            path = expand(value, index)
            if not Path(path).is_file():
                out.append((name, path))
    return out
