"""MkDocs hook: the docs link to repository files outside docs/ (scenario files, the
published leaderboard, a plugin's README), which read right on a repository browser.
On the site those files are copied under ``repo/`` and the links rewritten to the
copies; the published leaderboard comes whole, its site as ``repo/leaderboard/``. A link
to a repository file that does not exist stops the build."""

from __future__ import annotations

import posixpath
import re
from pathlib import Path
from typing import Any

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File, Files

PREFIX = "repo"
LEADERBOARD = "leaderboard"
LINK = re.compile(r"(\]\()([^)\s]+)(\))")
FENCE = re.compile(r"(```.*?```)", re.S)


def _root(config: Any) -> Path:
    return Path(config["config_file_path"]).resolve().parent


def _resolved(page_path: str, target: str) -> tuple[str, str] | None:
    """(repository path, anchor) a relative link of the page names; None for a URL, an
    anchor of the page itself or an absolute path."""
    if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith(("#", "/")):
        return None
    path, _, anchor = target.partition("#")
    resolved = posixpath.normpath(posixpath.join(posixpath.dirname(page_path), path))
    return (resolved + ("/" if path.endswith("/") else ""), anchor)


def _listing(config: Any, files: Files, folder: str) -> None:
    """An index page of a linked folder, each of its files copied."""
    root = _root(config)
    entries = sorted(p.name for p in (root / folder).iterdir() if p.is_file())
    for name in entries:
        _copy(config, files, f"{folder}/{name}")
    lines = [f"# `{folder}/`", ""] + [f"- [`{name}`]({name})" for name in entries]
    files.append(File.generated(config, f"{PREFIX}/{folder}/index.md",
                                content="\n".join(lines) + "\n"))


def _copy(config: Any, files: Files, repo_path: str) -> File:
    uri = f"{PREFIX}/{repo_path}"
    found = files.get_file_from_path(uri)
    if found is None:
        found = File.generated(config, uri, abs_src_path=str(_root(config) / repo_path))
        files.append(found)
    return found


def on_files(files: Files, config: Any) -> Files:
    root = _root(config)
    for path in sorted((root / LEADERBOARD).rglob("*")):
        if path.is_file() and path.name != "README.md":
            _copy(config, files, path.relative_to(root).as_posix())
    queue = [f for f in files if f.is_documentation_page() and f.abs_src_path]
    while queue:
        page = queue.pop()
        page_path = Path(page.abs_src_path).resolve().relative_to(root).as_posix()
        text = FENCE.sub("", Path(page.abs_src_path).read_text(encoding="utf-8"))
        for _, target, _ in LINK.findall(text):
            found = _resolved(page_path, target)
            if found is None or found[0].startswith("docs/") or \
                    found[0] == f"{LEADERBOARD}/README.md":
                continue
            repo_path = found[0].rstrip("/")
            where = root / repo_path
            if not where.exists() or not where.resolve().is_relative_to(root):
                raise PluginError(f"{page_path}: link {target}: no such file in the "
                                  f"repository")
            if where.is_dir():
                _listing(config, files, repo_path)
            elif files.get_file_from_path(f"{PREFIX}/{repo_path}") is None:
                added = _copy(config, files, repo_path)
                if added.is_documentation_page():
                    queue.append(added)
    return files


def _rewrite(page_uri: str, page_path: str, target: str) -> str:
    found = _resolved(page_path, target)
    if found is None:
        return target
    resolved, anchor = found
    if resolved.startswith("docs/"):
        destination = resolved.removeprefix("docs/")
    elif resolved == f"{LEADERBOARD}/README.md":
        destination, anchor = f"{PREFIX}/{LEADERBOARD}/index.html", ""
    elif resolved.endswith("/"):
        destination = f"{PREFIX}/{resolved}index.md"
    else:
        destination = f"{PREFIX}/{resolved}"
    relative = posixpath.relpath(destination, posixpath.dirname(page_uri) or ".")
    return relative + (f"#{anchor}" if anchor else "")


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    if not page.file.abs_src_path:
        return markdown
    root = _root(config)
    source = Path(page.file.abs_src_path).resolve()
    if not source.is_relative_to(root):
        return markdown
    page_path = source.relative_to(root).as_posix()
    parts = FENCE.split(markdown)
    for index in range(0, len(parts), 2):  # the even parts are outside code fences
        parts[index] = LINK.sub(lambda m: m.group(1) + _rewrite(page.file.src_uri, page_path,
                                                                m.group(2)) + m.group(3),
                                parts[index])
    return "".join(parts)
