"""pydantic validation errors -> one line per problem, naming the file and the dotted key."""

from __future__ import annotations

import difflib
import types
import typing
from collections.abc import Sequence
from typing import Any

from pydantic import BaseModel, ValidationError


def dotted_key(location: Sequence[int | str]) -> str:
    return ".".join(str(part) for part in location)


def _unwrap(annotation: Any) -> list[Any]:
    """The candidate types an annotation allows (through Optional, list, dict)."""
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        return [t for arg in typing.get_args(annotation) for t in _unwrap(arg)]
    return [annotation]


def _model_at(model: type[BaseModel], location: Sequence[int | str]) -> type[BaseModel] | None:
    """The model class that holds the key at ``location`` (the last part excluded)."""
    current: Any = model
    for part in location:
        if isinstance(part, int):
            continue  # a list index: the element type was unwrapped with the field
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            return None
        field = current.model_fields.get(str(part))
        if field is None:
            return None
        current = None
        for candidate in _unwrap(field.annotation):
            if typing.get_origin(candidate) is list:
                candidate = typing.get_args(candidate)[0]
            if isinstance(candidate, type) and issubclass(candidate, BaseModel):
                current = candidate
                break
    if isinstance(current, type) and issubclass(current, BaseModel):
        return current
    return None


def did_you_mean(word: str, options: Sequence[str]) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


def describe_errors(error: ValidationError, model: type[BaseModel],
                    prefix: Sequence[int | str] = ()) -> list[str]:
    """``"dotted.key: message"`` lines for every error pydantic found."""
    lines = []
    for item in error.errors():
        location = [part for part in item["loc"] if isinstance(part, int | str)]
        key = dotted_key([*prefix, *location]) or "(top level)"
        kind = item["type"]
        if kind == "extra_forbidden":
            holder = _model_at(model, location[:-1])
            options = sorted(holder.model_fields) if holder else []
            message = "unknown key" + did_you_mean(str(location[-1]), options)
            if options:
                message += f" (known: {', '.join(options)})"
        elif kind == "missing":
            message = "required key is missing"
        else:
            message = item["msg"]
            if kind.startswith("value_error"):
                message = message.removeprefix("Value error, ")
            value = item.get("input")
            if not isinstance(value, dict | list) and kind != "value_error":
                message += f" (got {value!r})"
        lines.append(f"{key}: {message}")
    return lines
