"""The ``register`` callback a registration hook receives: one shape for every kind."""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, TypeVar

from vbench.api.components import Backend, Controller, Perturbation
from vbench.api.contexts import (
    BackendContext,
    ControllerContext,
    ExecutorContext,
    PerturbationContext,
    TextureSetContext,
)
from vbench.api.executor import Executor
from vbench.api.frames import TextureSet
from vbench.api.params import Params

P = TypeVar("P", bound=Params)
ContextT = TypeVar("ContextT", covariant=True)
ComponentT = TypeVar("ComponentT", contravariant=True)


class Registrar(Protocol[ContextT, ComponentT]):
    """``register(name, factory, params=Model, description=...)``: registers a component
    built by ``factory(params, context)``, ``params`` an instance of ``Model``.

    ``Registrar[BackendContext, Backend]`` takes backend factories (mypy checks a factory
    against its kind). ``argument`` (texture sets only) names the field that
    ``"name:VALUE"`` in a scenario sets (e.g. a folder's ``path``); a set without one takes
    no argument.
    """

    def __call__(self, name: str, factory: Callable[[P, ContextT], ComponentT], *,
                 params: type[P], description: str = "", argument: str | None = None
                 ) -> None: ...


BackendRegistrar = Registrar[BackendContext, Backend]
PerturbationRegistrar = Registrar[PerturbationContext, Perturbation]
ControllerRegistrar = Registrar[ControllerContext, Controller]
TextureSetRegistrar = Registrar[TextureSetContext, TextureSet]
ExecutorRegistrar = Registrar[ExecutorContext, Executor]
