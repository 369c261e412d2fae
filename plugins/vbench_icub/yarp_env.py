"""Where vbench's own YARP build lives, and the environment its tools and bindings need.

``vbench icub install-yarp`` builds YARP into ``<cache>/vbench/yarp/<hash>``, where the
hash is that of the build recipe (:data:`RECIPE_FILES`) and ``<cache>`` is
``$XDG_CACHE_HOME`` or ``~/.cache``. Nothing here needs a variable set by the user.
"""

from __future__ import annotations

import hashlib
import os
import sys
from collections.abc import Mapping
from pathlib import Path
from types import ModuleType

from vbench.api import VbenchError

RECIPE_DIR = Path(__file__).resolve().parent / "recipe"
#: The files whose contents decide the build (and so the cache key).
RECIPE_FILES = ("build_yarp.sh", "fakeMotionControl-3.5.0.patch")
#: Written last by the installer: a prefix without it is an unfinished build.
COMPLETE_MARKER = ".vbench-complete"
YARP_VERSION = "3.5.0"


class YarpNotInstalled(VbenchError):
    """vbench's YARP build is missing."""


def recipe_hash() -> str:
    """The first 16 hex digits of the sha256 of the recipe files (names and contents)."""
    digest = hashlib.sha256()
    for name in RECIPE_FILES:
        digest.update(name.encode() + b"\0")
        digest.update((RECIPE_DIR / name).read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


def cache_root() -> Path:
    """The folder holding the YARP builds: ``<XDG_CACHE_HOME or ~/.cache>/vbench/yarp``."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vbench" / "yarp"


def prefix_path() -> Path:
    """Where the build of the current recipe goes (whether or not it is there yet)."""
    return cache_root() / recipe_hash()


def is_complete(prefix: Path) -> bool:
    """Whether ``prefix`` holds a finished build."""
    return (prefix / COMPLETE_MARKER).is_file()


def find_prefix() -> Path | None:
    """The finished build of the current recipe, or None."""
    prefix = prefix_path()
    return prefix if is_complete(prefix) else None


def require_prefix() -> Path:
    """The finished build, or :class:`YarpNotInstalled` telling how to make it."""
    prefix = find_prefix()
    if prefix is None:
        raise YarpNotInstalled(
            f"YARP {YARP_VERSION} is not built for vbench (no finished build in "
            f"{prefix_path()}): run `vbench icub install-yarp` (5-9 minutes)")
    return prefix


def python_dir(prefix: Path) -> Path:
    """The folder of the ``yarp`` Python bindings."""
    return prefix / "lib" / "python3" / "site-packages"


def _prepend(value: str, existing: str | None) -> str:
    return value if not existing else f"{value}{os.pathsep}{existing}"


def subprocess_env(base: Mapping[str, str] | None = None,
                   prefix: Path | None = None) -> dict[str, str]:
    """``base`` (default: this process's environment) with YARP's tools, libraries,
    bindings and plugins first on the paths."""
    prefix = prefix or require_prefix()
    env = dict(os.environ if base is None else base)
    env["PATH"] = _prepend(str(prefix / "bin"), env.get("PATH"))
    env["LD_LIBRARY_PATH"] = _prepend(str(prefix / "lib"), env.get("LD_LIBRARY_PATH"))
    env["PYTHONPATH"] = _prepend(str(python_dir(prefix)), env.get("PYTHONPATH"))
    env["YARP_DATA_DIRS"] = _prepend(str(prefix / "share" / "yarp"), env.get("YARP_DATA_DIRS"))
    return env


def executable(name: str, prefix: Path | None = None) -> str:
    """The path of one of YARP's tools (``yarpserver``, ``yarpdev``, ``yarp``)."""
    path = (prefix or require_prefix()) / "bin" / name
    if not path.is_file():
        raise YarpNotInstalled(f"{path} is missing: rerun `vbench icub install-yarp --force`")
    return str(path)


def import_yarp() -> ModuleType:
    """The ``yarp`` bindings of vbench's build, importable without any set-up.

    Also points this process's ``YARP_DATA_DIRS`` at the build, or YARP finds no device
    plugin (e.g. remote_controlboard).
    """
    prefix = require_prefix()
    bindings = str(python_dir(prefix))
    if bindings not in sys.path:
        sys.path.insert(0, bindings)
    data = str(prefix / "share" / "yarp")
    dirs = os.environ.get("YARP_DATA_DIRS", "")
    if data not in dirs.split(os.pathsep):
        os.environ["YARP_DATA_DIRS"] = _prepend(data, dirs or None)
    import yarp  # type: ignore[import-not-found,unused-ignore]

    module: ModuleType = yarp
    return module
