"""The plugin host: loads entry points of group ``vbench`` and collects what they register.

Built-in plugins go through the same entry points as third-party ones. A plugin that
fails to import, or whose registration hook raises, is recorded as a
:class:`PluginFailure` and left out; everything else keeps working.
"""

from __future__ import annotations

import difflib
import traceback
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any

import pluggy
from pydantic import BaseModel

from vbench import executors, hookspecs
from vbench.api import NoParams
from vbench.errors import ComponentError

ENTRY_POINT_GROUP = "vbench"

#: Component kinds and the registration hook of each.
KINDS: dict[str, str] = {
    "backend": "vbench_register_backends",
    "perturbation": "vbench_register_perturbations",
    "controller": "vbench_register_controllers",
    "texture_set": "vbench_register_texture_sets",
    "executor": "vbench_register_executors",
}


@dataclass(frozen=True)
class ComponentSpec:
    """A registered component: how to build it and what parameters it takes."""

    kind: str
    name: str
    factory: Callable[..., Any]
    params: type[BaseModel]
    description: str
    plugin: str

    def validate(self, raw: dict[str, Any], context: dict[str, Any] | None = None) -> BaseModel:
        """The component's parameters, validated by its own model (raises pydantic errors);
        ``context`` is pydantic's validation context (e.g. :data:`vbench.api.RESTORING`)."""
        return self.params.model_validate(raw, context=context)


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
    registered: list[tuple[str, str]] = field(default_factory=list)


@dataclass
class Registry:
    """Every component registered by the loaded plugins, by kind and name."""

    components: dict[str, dict[str, ComponentSpec]] = field(
        default_factory=lambda: {kind: {} for kind in KINDS})
    plugins: dict[str, PluginInfo] = field(default_factory=dict)
    failures: list[PluginFailure] = field(default_factory=list)
    manager: pluggy.PluginManager = field(
        default_factory=lambda: pluggy.PluginManager(ENTRY_POINT_GROUP))

    def names(self, kind: str) -> list[str]:
        return sorted(self.components[kind])

    def get(self, kind: str, name: str) -> ComponentSpec:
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

    def plugin_versions(self) -> dict[str, str]:
        return {name: f"{info.distribution} {info.version}" for name, info in
                sorted(self.plugins.items())}


def _entry_points() -> list[metadata.EntryPoint]:
    seen: dict[str, metadata.EntryPoint] = {}
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        seen.setdefault(ep.name, ep)
    return [seen[name] for name in sorted(seen)]


def _register_into(registry: Registry, plugin: str, kind: str) -> Callable[..., None]:
    def register(name: str, factory: Callable[..., Any],
                 params: type[BaseModel] | None = None, description: str = "") -> None:
        if not isinstance(name, str) or not name:
            raise ComponentError(f"plugin {plugin} registered a {kind} without a name")
        if name in registry.components[kind]:
            other = registry.components[kind][name].plugin
            raise ComponentError(f"{kind} '{name}' is already registered by plugin {other}")
        doc_lines = (factory.__doc__ or "").strip().splitlines()
        registry.components[kind][name] = ComponentSpec(
            kind=kind, name=name, factory=factory, params=params or NoParams,
            description=description or (doc_lines[0] if doc_lines else ""), plugin=plugin)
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
    loaded: list[tuple[str, object]] = [("vbench.executors", executors)]
    registry.plugins["vbench.executors"] = PluginInfo(
        "vbench.executors", executors.__name__, "vbench", _core_version())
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
        for impl in getattr(manager.hook, hook_name).get_hookimpls():
            _call_registration(registry, impl, kind)
    return registry


def _call_registration(registry: Registry, impl: pluggy.HookImpl, kind: str) -> None:
    plugin = impl.plugin_name
    try:
        impl.function(register=_register_into(registry, plugin, kind))
    except Exception as exc:
        registry.failures.append(PluginFailure(
            plugin, f"register {kind}s", f"{type(exc).__name__}: {exc}", traceback.format_exc()))


def add_commands(registry: Registry, cli: Any) -> None:
    """Let every plugin add its subcommands to ``cli``; a hook that raises is recorded."""
    for impl in registry.manager.hook.vbench_register_commands.get_hookimpls():
        try:
            impl.function(cli=cli)
        except Exception as exc:
            registry.failures.append(PluginFailure(
                impl.plugin_name, "register commands", f"{type(exc).__name__}: {exc}",
                traceback.format_exc()))


def _core_version() -> str:
    from vbench import __version__
    return __version__


_cached: dict[str, Registry] = {}


def default_registry() -> Registry:
    """The registry of the installed plugins, loaded once per process."""
    if "default" not in _cached:
        _cached["default"] = load_registry()
    return _cached["default"]

