"""The hooks a vbench plugin can implement.

Every registration hook receives a ``register`` callback and calls it once per
component it provides::

    register(name, factory, params=MyParams, description="...")

``params`` is a :class:`vbench.api.Params` model: the plugin's own validation of the
``params`` table a scenario gives the component. What the factory is called with
depends on the kind of component (below). Hooks are never renamed or changed; new
ones are added.
"""

from __future__ import annotations

from collections.abc import Callable

import click
import pluggy

hookspec = pluggy.HookspecMarker("vbench")
hookimpl = pluggy.HookimplMarker("vbench")

Register = Callable[..., None]


@hookspec
def vbench_register_backends(register: Register) -> None:
    """Register simulator or robot backends: ``factory(params) -> vbench.api.Backend``."""


@hookspec
def vbench_register_perturbations(register: Register) -> None:
    """Register right-camera insults: ``factory(params, camera) -> vbench.api.Perturbation``."""


@hookspec
def vbench_register_controllers(register: Register) -> None:
    """Register controllers: ``factory(params, context) -> vbench.api.Controller``.

    ``context`` is a :class:`vbench.api.ControllerContext` (random generator, seed).
    """


@hookspec
def vbench_register_texture_sets(register: Register) -> None:
    """Register texture sets: ``factory(argument) -> vbench.api.TextureSet``.

    A scenario names a set as ``"name"`` or ``"name:argument"`` (e.g.
    ``"folder:/data/my-images"``); ``argument`` is the text after the colon, or None.
    """


@hookspec
def vbench_register_executors(register: Register) -> None:
    """Register job executors: ``factory(options) -> vbench.api.Executor``.

    ``options`` is a :class:`vbench.api.ExecutorOptions` (``--jobs``).
    """


@hookspec
def vbench_register_commands(cli: click.Group) -> None:
    """Add subcommands to the ``vbench`` command-line group."""

