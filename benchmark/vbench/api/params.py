"""A component's parameters: the base model, the mark of a file it starts from, and the
mark of a parameter added after runs were stored."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ConfigDict


class Params(BaseModel):
    """Base class of a component's parameter model: frozen, unknown keys are errors.

    Give every field a ``description`` and a default, or (for a required field) an
    ``examples=[...]`` value the conformance kit can build the component with; ranges
    with ``Field(gt=..., le=...)``. Validators check the values alone: what depends on
    other plugins (a texture set's name) the core checks against the registry it uses.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)


class NoParams(Params):
    """For components that take no parameters."""


@dataclass(frozen=True)
class StartsFrom:
    """Marks a ``str | None`` field of a :class:`Params` model as a file the component
    starts from (e.g. a learned state), as ``Annotated[str | None, StartsFrom()]``.

    The core checks at validation that the file exists for every seed (``{seed}`` in the
    path stands for the seed index), hands the component the path with ``{seed}``
    expanded, and sets the field to None when it rebuilds a finished run to load the
    run's own stored state instead: the component simply loads what the field names.
    """


@dataclass(frozen=True)
class AddedLater:
    """Marks a :class:`Params` field added after runs were stored, as
    ``Annotated[float, AddedLater()] = Field(old_behaviour, ...)``: a job's key holds the
    field only when it differs from its default, so the runs stored before it keep their
    keys (and resume). Its default must be the behaviour those runs had.
    """


def marked_fields(model: type[Params], mark: type[Any]) -> list[str]:
    """The names of ``model``'s fields annotated with an instance of ``mark``
    (:class:`StartsFrom`, :class:`AddedLater`)."""
    return [name for name, info in model.model_fields.items()
            if any(isinstance(item, mark) for item in info.metadata)]
