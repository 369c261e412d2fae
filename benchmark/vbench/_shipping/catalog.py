"""The scenarios that ship with vbench, found by name from any folder.

The repository's ``scenarios/`` folder is the source; the package carries it as
``vbench/_shipping/scenarios`` (a link in the source tree, files in the wheel and the sdist), so an
installed vbench runs ``vbench run tilt_sweep`` where no scenario file is in sight.

An argument names a file when that file exists; otherwise a bare name (``tilt_sweep`` or
``tilt_sweep.toml``) names a shipped scenario. A file wins over a shipped scenario of the
same name, and :class:`Located` says which one was taken.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

from vbench._host.validation import did_you_mean
from vbench.errors import ScenarioError

SUFFIX = ".toml"


def shipped_folder() -> Path:
    """The folder of the shipped scenarios inside the installed package."""
    return Path(__file__).resolve().parent / "scenarios"


def shipped_names() -> list[str]:
    """The names of the shipped scenarios and suites, sorted."""
    folder = shipped_folder()
    return sorted(path.stem for path in folder.glob(f"*{SUFFIX}")) if folder.is_dir() else []


def shipped_path(name: str) -> Path | None:
    """The shipped file of ``name`` (with or without ``.toml``), or None."""
    stem = name.removesuffix(SUFFIX)
    if not stem or "/" in stem or "\\" in stem or stem.startswith("."):
        return None
    path = shipped_folder() / f"{stem}{SUFFIX}"
    return path if path.is_file() else None


def is_bare_name(argument: str) -> bool:
    """Whether ``argument`` could be a shipped name (no folder in it)."""
    return bool(argument) and Path(argument).name == argument and argument not in (".", "..")


@dataclass(frozen=True)
class Located:
    """Where a scenario argument was found, and what to tell the user about it."""

    argument: str
    path: Path
    shipped: bool
    note: str | None = None


def locate(argument: str | Path) -> Located:
    """The file a command-line argument names: a path that exists, else a shipped name."""
    text = str(argument)
    path = Path(text)
    name_match = shipped_path(text) if is_bare_name(text) else None
    if path.is_file():
        note = (f"{text}: using the file {path.resolve()}, not the shipped scenario "
                f"'{name_match.stem}' of the same name" if name_match is not None else None)
        return Located(text, path, False, note)
    if name_match is not None:
        return Located(text, name_match, True,
                       f"{text}: the shipped scenario '{name_match.stem}' ({name_match})")
    if path.exists() or not is_bare_name(text):
        return Located(text, path, False)  # reading it reports what is wrong with it
    raise ScenarioError(f"{text}: no such scenario file, and no shipped scenario of that name"
                        + (did_you_mean(text.removesuffix(SUFFIX), shipped_names()) or
                           " (`vbench scenarios` lists them)"))


def member(suite: Path, entry: str) -> Path:
    """A suite's member: a file beside the suite (as written, or with ``.toml``) wins,
    else a shipped scenario of that name."""
    for candidate in (suite.parent / entry, suite.parent / f"{entry}{SUFFIX}"):
        if candidate.is_file():
            return candidate
    found = shipped_path(entry) if is_bare_name(entry) else None
    if found is not None:
        return found
    return suite.parent / entry  # reading it reports it missing, with the suite's folder


def copy(name: str, folder: Path) -> Path:
    """Copy the shipped scenario ``name`` into ``folder`` (created); refuses to overwrite."""
    source = shipped_path(name)
    if source is None:
        raise ScenarioError(f"{name}: no shipped scenario of that name"
                            + (did_you_mean(name.removesuffix(SUFFIX), shipped_names()) or
                               " (`vbench scenarios` lists them)"))
    target = folder / source.name
    if target.exists():
        raise ScenarioError(f"{target}: already exists; remove it or copy into another folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)
    except OSError as exc:
        raise ScenarioError(f"{target}: cannot write the copy ({exc})") from None
    return target
