"""The plugin host: loads entry points of group ``vbench`` and collects what they register.

Built-in plugins, the executors of the core among them, go through the same entry points
as third-party ones. A plugin that fails to import, or whose registration hook raises,
is recorded as a :class:`PluginFailure` and left out; everything else keeps working.
"""

from __future__ import annotations

import difflib
import traceback
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, Literal

import click
import pluggy
from pydantic import ValidationError

from vbench import hookspecs
from vbench.api import Params
from vbench.errors import ComponentError

ENTRY_POINT_GROUP = "vbench"

ComponentKind = Literal["backend", "perturbation", "controller", "texture_set", "executor"]

#: Component kinds and the registration hook of each.
KINDS: dict[ComponentKind, str] = {
    "backend": "vbench_register_backends",
    "perturbation": "vbench_register_perturbations",
    "controller": "vbench_register_controllers",
    "texture_set": "vbench_register_texture_sets",
    "executor": "vbench_register_executors",
}


@dataclass(frozen=True)
class ComponentSpec:
    """A registered component: its factory ``(params, context)`` and its parameter model.

    ``argument`` (texture sets) names the parameter that ``"name:VALUE"`` sets.
    """

    kind: ComponentKind
    name: str
    factory: Callable[[Any, Any], Any]
    params: type[Params]
    description: str
    plugin: str
    argument: str | None = None

    def validate(self, raw: Mapping[str, Any]) -> Params:
        """The component's parameters, validated by its own model (raises pydantic errors)."""
        return self.params.model_validate(dict(raw))

    def parse(self, raw: Mapping[str, Any], location: str) -> Params:
        """:meth:`validate`, with any error as one :class:`ComponentError` naming ``location``."""
        try:
            return self.validate(raw)
        except ValidationError as exc:
            from vbench._host.validation import describe_errors

            lines = describe_errors(exc, self.params, prefix=(*location.split("."),))
            raise ComponentError("; ".join(lines)) from None

    def build(self, params: Params, context: object) -> Any:
        """Call the factory; a component of the wrong type is the plugin's error."""
        if not isinstance(params, self.params):
            raise ComponentError(f"{self.kind} '{self.name}' takes {self.params.__name__}, "
                                 f"got {type(params).__name__}")
        return self.factory(params, context)


@dataclass(frozen=True)
class PluginFailure:
    """A plugin left out, and why."""

    plugin: str
    stage: str
    error: str
    traceback: str


@dataclass
class PluginInfo:
    """A loaded plugin: its entry point, distribution and what it registered."""

    name: str
    module: str
    distribution: str
    version: str
    registered: list[tuple[ComponentKind, str]] = field(default_factory=list)


@dataclass
class Registry:
    """Every component registered by the loaded plugins, by kind and name."""

    components: dict[ComponentKind, dict[str, ComponentSpec]] = field(
        default_factory=lambda: {kind: {} for kind in KINDS})
    plugins: dict[str, PluginInfo] = field(default_factory=dict)
    failures: list[PluginFailure] = field(default_factory=list)
    manager: pluggy.PluginManager = field(
        default_factory=lambda: pluggy.PluginManager(ENTRY_POINT_GROUP))

    def names(self, kind: ComponentKind) -> list[str]:
        return sorted(self.components[kind])

    def get(self, kind: ComponentKind, name: str) -> ComponentSpec:
        """The named component, or a :class:`ComponentError` with a did-you-mean."""
        known = self.components[kind]
        if name in known:
            return known[name]
        label = kind.replace("_", " ")
        message = f"unknown {label} '{name}'"
        close = difflib.get_close_matches(name, list(known), n=1)
        if close:
            message += f"; did you mean '{close[0]}'?"
        message += f" (available: {', '.join(sorted(known)) or 'none'})"
        if self.failures:
            failed = ", ".join(f"{f.plugin} ({f.error})" for f in self.failures)
            message += f"; plugins that failed to load: {failed}; see `vbench plugins`"
        raise ComponentError(message)

    def of_plugin(self, plugin: str) -> list[ComponentSpec]:
        """What one plugin registered, in registration order."""
        info = self.plugins.get(plugin)
        if info is None:
            raise ComponentError(f"no plugin named '{plugin}' is loaded" + difflib_hint(
                plugin, list(self.plugins)) + f" (loaded: {', '.join(sorted(self.plugins))})")
        return [self.components[kind][name] for kind, name in info.registered]

    def plugin_versions(self) -> dict[str, str]:
        return {name: f"{info.distribution} {info.version}" for name, info in
                sorted(self.plugins.items())}


def difflib_hint(word: str, options: list[str]) -> str:
    close = difflib.get_close_matches(word, options, n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def _entry_points() -> list[metadata.EntryPoint]:
    seen: dict[str, metadata.EntryPoint] = {}
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        seen.setdefault(ep.name, ep)
    return [seen[name] for name in sorted(seen)]


def _registrar(registry: Registry, plugin: str, kind: ComponentKind) -> Callable[..., None]:
    """The ``register`` callback a plugin's hook of ``kind`` receives."""
    def register(name: str, factory: Callable[[Any, Any], Any], *,
                 params: type[Params], description: str = "",
                 argument: str | None = None) -> None:
        if not isinstance(name, str) or not name:
            raise ComponentError(f"plugin {plugin} registered a {kind} without a name")
        if not callable(factory):
            raise ComponentError(f"plugin {plugin}: the factory of {kind} '{name}' is not "
                                 f"callable")
        if not (isinstance(params, type) and issubclass(params, Params)):
            raise ComponentError(f"plugin {plugin}: {kind} '{name}': params must be a "
                                 f"vbench.api.Params model")
        if argument is not None and (kind != "texture_set" or argument not in
                                     params.model_fields):
            raise ComponentError(f"plugin {plugin}: {kind} '{name}': argument {argument!r} "
                                 f"is not a field of {params.__name__}")
        if name in registry.components[kind]:
            other = registry.components[kind][name].plugin
            raise ComponentError(f"{kind} '{name}' is already registered by plugin {other}")
        doc_lines = (factory.__doc__ or "").strip().splitlines()
        registry.components[kind][name] = ComponentSpec(
            kind=kind, name=name, factory=factory, params=params,
            description=description or (doc_lines[0] if doc_lines else ""), plugin=plugin,
            argument=argument)
        registry.plugins[plugin].registered.append((kind, name))
    return register


def _describe(ep: metadata.EntryPoint | None, name: str, module: object) -> PluginInfo:
    dist = getattr(ep, "dist", None) if ep else None
    return PluginInfo(
        name=name, module=getattr(module, "__name__", type(module).__name__),
        distribution=dist.metadata["Name"] if dist else "(in-process)",
        version=dist.version if dist else "")


def load_registry(extra_plugins: Iterable[object] = (), *,
                  entry_points: bool = True) -> Registry:
    """Load the plugins and collect their components.

    ``extra_plugins`` are objects with hook implementations registered in-process
    (used by tests, as simonw/llm's plugins are tested).
    """
    registry = Registry()
    manager = registry.manager
    manager.add_hookspecs(hookspecs)
    loaded: list[tuple[str, object]] = []
    if entry_points:
        for ep in _entry_points():
            try:
                module = ep.load()
            except Exception as exc:  # a broken plugin must not break the others
                registry.failures.append(PluginFailure(
                    ep.name, "import", f"{type(exc).__name__}: {exc}", traceback.format_exc()))
                continue
            registry.plugins[ep.name] = _describe(ep, ep.name, module)
            loaded.append((ep.name, module))
    for index, plugin in enumerate(extra_plugins):
        name = getattr(plugin, "__name__", None) or f"{type(plugin).__name__}-{index}"
        registry.plugins[name] = _describe(None, name, plugin)
        loaded.append((name, plugin))
    for name, plugin in loaded:
        try:
            manager.register(plugin, name=name)
        except Exception as exc:  # e.g. a hook implementation with the wrong arguments
            registry.plugins.pop(name, None)
            registry.failures.append(PluginFailure(
                name, "register", f"{type(exc).__name__}: {exc}", traceback.format_exc()))
    for kind, hook_name in KINDS.items():
        for plugin_name in _implementers(manager, hook_name):
            _call_plugin(registry, plugin_name, hook_name, f"register {kind}s",
                         register=_registrar(registry, plugin_name, kind))
    return registry


def _implementers(manager: pluggy.PluginManager, hook_name: str) -> list[str]:
    """The plugins implementing a hook, in the order they were registered."""
    impls = getattr(manager.hook, hook_name).get_hookimpls()
    return [impl.plugin_name for impl in impls]


def _call_plugin(registry: Registry, plugin_name: str, hook_name: str, stage: str,
                 **arguments: object) -> None:
    """Call one plugin's implementation of a hook through pluggy; record what it raises."""
    manager = registry.manager
    others = [plugin for name, plugin in manager.list_name_plugin()
              if name != plugin_name and plugin is not None]
    caller = manager.subset_hook_caller(hook_name, remove_plugins=others)
    try:
        caller(**arguments)
    except Exception as exc:
        registry.failures.append(PluginFailure(
            plugin_name, stage, f"{type(exc).__name__}: {exc}", traceback.format_exc()))


def add_commands(registry: Registry, cli: click.Group) -> None:
    """Let every plugin add its subcommands to ``cli``; a hook that raises is recorded."""
    for plugin_name in _implementers(registry.manager, "vbench_register_commands"):
        _call_plugin(registry, plugin_name, "vbench_register_commands", "register commands",
                     cli=cli)


_cached: dict[str, Registry] = {}


def default_registry() -> Registry:
    """The registry of the installed plugins, loaded once per process."""
    if "default" not in _cached:
        _cached["default"] = load_registry()
    return _cached["default"]
