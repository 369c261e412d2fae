"""A published leaderboard folder: its README.md and index.html, one section per scenario.

Publishing some scenarios replaces their sections and keeps the others', so a scenario
rerun into its own database can be published without the databases of the rest.
"""

from __future__ import annotations

import html
import re
from collections.abc import Callable, Mapping
from pathlib import Path

MARKDOWN_HEADER = "# vbench leaderboard\n\n"
HTML_HEADER = ("<!doctype html><meta charset=utf-8><title>vbench leaderboard</title>"
               "<style>td,th{padding:2px 8px;border-bottom:1px solid #ddd}</style>\n")
_MARKDOWN_TITLE = re.compile(r"^## (.+)$", re.M)
_HTML_TITLE = re.compile(r"<h2>(.*?)</h2>")


def published_sections(folder: Path) -> tuple[dict[str, str], dict[str, str]]:
    """The Markdown and HTML sections of an earlier publication in ``folder``, by scenario
    (none for a file that vbench did not write)."""
    return (_split(folder / "README.md", MARKDOWN_HEADER, _MARKDOWN_TITLE, str),
            _split(folder / "index.html", HTML_HEADER, _HTML_TITLE, html.unescape))


def _split(path: Path, header: str, title: re.Pattern[str],
           unquote: Callable[[str], str]) -> dict[str, str]:
    if not path.is_file():
        return {}
    text = path.read_text(encoding="utf-8")
    if not text.startswith(header):
        return {}
    body = text[len(header):]
    starts = [match.start() for match in title.finditer(body)]
    sections = {}
    for start, end in zip(starts, [*starts[1:], len(body)], strict=True):
        chunk = body[start:end]
        name = title.match(chunk)
        assert name is not None  # each chunk starts where a title was found
        sections[unquote(name.group(1))] = _tidy(chunk)
    return sections


def _tidy(section: str) -> str:
    return section.rstrip("\n") + "\n"


def write_publication(folder: Path, markdown: Mapping[str, str], pages: Mapping[str, str]
                      ) -> None:
    """README.md and index.html with the given sections in order of scenario name."""
    (folder / "README.md").write_text(
        MARKDOWN_HEADER + "\n".join(_tidy(markdown[name]) for name in sorted(markdown)),
        encoding="utf-8")
    (folder / "index.html").write_text(
        HTML_HEADER + "".join(_tidy(pages[name]) for name in sorted(pages)), encoding="utf-8")
