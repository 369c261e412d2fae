"""Imports a plugin defers until its components are used (public, for plugins).

``vbench --help``, ``validate`` and ``results`` load every plugin to list what it
registers; a plugin whose components need numba kernels or a simulator should not make
them pay for it. :func:`deferred` is a factory that imports its class on the first build,
and :func:`lazy_exports` a module ``__getattr__`` (PEP 562) that imports a package's
public names on first access.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def _resolve(target: str) -> Any:
    """``"package.module:Name.attribute"`` -> the object it names."""
    module_name, _, path = target.partition(":")
    value: Any = importlib.import_module(module_name)
    for part in path.split(".") if path else ():
        value = getattr(value, part)
    return value


def deferred(target: str, description: str = "") -> Callable[[Any, Any], Any]:
    """A component factory ``(params, context)`` calling ``target`` (``"module:callable"``),
    imported on its first call."""
    def factory(params: Any, context: Any) -> Any:
        return _resolve(target)(params, context)

    factory.__doc__ = description or f"builds {target} (imported on first use)"
    factory.__qualname__ = factory.__name__ = f"deferred({target})"
    return factory


def lazy_exports(package: str, exports: Mapping[str, str]) -> Callable[[str], Any]:
    """A ``__getattr__`` for ``package`` that imports ``exports[name]`` (a module) on the
    first access of ``name``; other names raise AttributeError as usual."""
    def __getattr__(name: str) -> Any:
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(exports[name]), name)
    return __getattr__
