"""The hooks a vbench plugin can implement.

Every registration hook receives the registrar of its kind, a
:class:`vbench.api.Registrar` typed by the kind's context and component
(``ControllerRegistrar`` is ``Registrar[ControllerContext, Controller]``), and calls it
once per component it provides::

    @hookimpl
    def vbench_register_controllers(register: ControllerRegistrar) -> None:
        register("hold", Hold, params=HoldParams, description="never moves")

Every factory has one shape, ``factory(params, context) -> component``: ``params`` is an
instance of the registered :class:`vbench.api.Params` model (the plugin's own
validation of the ``params`` table a scenario gives the component) and ``context`` the
kind's context (:class:`vbench.api.BackendContext`, ...). Hooks are not renamed; new
ones are added.

The host (:mod:`vbench._host.plugins`) calls each registration hook through pluggy, one plugin
at a time (a hook caller per plugin, ``PluginManager.subset_hook_caller``) rather than
all plugins in one call: that way every component is attributed to the plugin that
registered it, and a plugin whose hook raises is reported by name while the others
still register.
"""

from __future__ import annotations

import click
import pluggy

from vbench.api import (
    BackendRegistrar,
    ControllerRegistrar,
    ExecutorRegistrar,
    PerturbationRegistrar,
    TextureSetRegistrar,
)

hookspec = pluggy.HookspecMarker("vbench")
hookimpl = pluggy.HookimplMarker("vbench")


@hookspec
def vbench_register_backends(register: BackendRegistrar) -> None:
    """Register simulator or robot backends (:class:`vbench.api.Backend`)."""


@hookspec
def vbench_register_perturbations(register: PerturbationRegistrar) -> None:
    """Register right-camera insults (:class:`vbench.api.Perturbation`)."""


@hookspec
def vbench_register_controllers(register: ControllerRegistrar) -> None:
    """Register controllers (:class:`vbench.api.Controller`)."""


@hookspec
def vbench_register_texture_sets(register: TextureSetRegistrar) -> None:
    """Register texture sets (factories returning a :class:`vbench.api.TextureSet`).

    A scenario names a set as ``"name"``, ``"name:argument"`` (sugar for the field the
    registration names as ``argument``, e.g. ``"folder:/data/my-images"``) or as a table
    ``{ name = "...", params = { ... } }``.
    """


@hookspec
def vbench_register_executors(register: ExecutorRegistrar) -> None:
    """Register job executors (:class:`vbench.api.Executor`)."""


@hookspec
def vbench_register_commands(cli: click.Group) -> None:
    """Add subcommands to the ``vbench`` command-line group."""
