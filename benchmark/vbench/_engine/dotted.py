"""Dotted keys into a TOML document: ``protocol.train.iterations``, ``controllers.aec.params.eta``.

A segment indexes a list by position (``perturbations.0``) or, for a list of tables,
by the table's ``label`` or ``name`` (``controllers.aec``).
"""

from __future__ import annotations

import itertools
import tomllib
from collections.abc import Iterator, Mapping
from typing import Any

from vbench.errors import ScenarioError


def parse_value(text: str) -> Any:
    """A command-line value as TOML (``5``, ``0.1``, ``true``, ``[1, 2]``), else a string."""
    try:
        return tomllib.loads(f"value = {text}")["value"]
    except tomllib.TOMLDecodeError:
        return text


def split_key(key: str) -> list[str]:
    """A dotted key's segments; TOML quoting keeps dots inside one
    (``sweep."perturbations.0.params.angle"`` has two segments)."""
    if '"' not in key and "'" not in key:
        return key.split(".")
    try:
        node: Any = tomllib.loads(f"{key} = 0")
    except tomllib.TOMLDecodeError:
        raise ScenarioError(f"{key}: not a valid dotted key (quote a segment that holds dots "
                            f"with double quotes)") from None
    segments = []
    while isinstance(node, dict):
        ((segment, node),) = node.items()
        segments.append(segment)
    return segments


def parse_assignment(text: str, option: str = "--set") -> tuple[str, Any]:
    """``"a.b=1"`` -> ``("a.b", 1)``."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        example = ("--set protocol.train.iterations=2000" if option == "--set"
                   else f"{option} address=auto")
        raise ScenarioError(f"{option} {text!r}: expected KEY=VALUE, e.g. {example}")
    return key.strip(), parse_value(value.strip())


def _child(node: Any, segment: str, path: str, following: str) -> Any:
    if isinstance(node, dict):
        if segment not in node:
            if following.isdigit():
                raise ScenarioError(f"{path}: there is no list '{segment}' to index; "
                                    f"write the list in the file first")
            node[segment] = {}
        return node[segment]
    if isinstance(node, list):
        return node[_list_index(node, segment, path)]
    raise ScenarioError(f"{path}: '{segment}' is inside a value that is not a table or list")


def _list_index(items: list[Any], segment: str, path: str) -> int:
    if segment.isdigit():
        index = int(segment)
        if index >= len(items):
            raise ScenarioError(f"{path}: index {index} is out of range "
                                f"(the list has {len(items)} item(s))")
        return index
    names = [item.get("label") or item.get("name") if isinstance(item, dict) else None
             for item in items]
    if segment in names:
        return names.index(segment)
    known = ", ".join(str(name) for name in names if name) or "none"
    raise ScenarioError(f"{path}: no list item labelled or named '{segment}' (items: {known})")


def set_dotted(document: dict[str, Any], key: str, value: Any) -> None:
    """Set ``key`` in ``document`` in place, creating missing tables on the way."""
    segments = split_key(key)
    if any(not segment for segment in segments):
        raise ScenarioError(f"{key}: empty segment in dotted key")
    node: Any = document
    for segment, following in itertools.pairwise(segments):
        node = _child(node, segment, key, following)
    last = segments[-1]
    if isinstance(node, list):
        node[_list_index(node, last, key)] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise ScenarioError(f"{key}: '{segments[-2]}' is a value, not a table")


def flatten(table: Mapping[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    """Nested tables -> (dotted key, leaf value) pairs, in file order."""
    for key, value in table.items():
        dotted = f"{prefix}.{key}" if prefix else key
        if isinstance(value, Mapping):
            yield from flatten(value, dotted)
        else:
            yield dotted, value


def deep_merge(base: dict[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` updated by ``override``: tables merge key by key, other values replace."""
    merged = dict(base)
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), dict):
            merged[key] = deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged
