"""A published leaderboard folder's README.md: one Markdown section per scenario.

Publishing some scenarios replaces their sections and keeps the others', so a scenario
rerun into its own database can be published without the databases of the rest. (The
HTML site is rendered from the per-scenario records in ``data/``: :mod:`vbench._reporting.site`.)
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

MARKDOWN_HEADER = "# vbench leaderboard\n\n"
_MARKDOWN_TITLE = re.compile(r"^## (.+)$", re.M)


def published_sections(folder: Path) -> dict[str, str]:
    """The Markdown sections of an earlier publication in ``folder``, by scenario (none
    for a README that vbench did not write)."""
    path = folder / "README.md"
    if not path.is_file():
        return {}
    text = path.read_text(encoding="utf-8")
    if not text.startswith(MARKDOWN_HEADER):
        return {}
    body = text[len(MARKDOWN_HEADER):]
    starts = [match.start() for match in _MARKDOWN_TITLE.finditer(body)]
    sections = {}
    for start, end in zip(starts, [*starts[1:], len(body)], strict=True):
        chunk = body[start:end]
        name = _MARKDOWN_TITLE.match(chunk)
        assert name is not None  # each chunk starts where a title was found
        sections[name.group(1)] = _tidy(chunk)
    return sections


def _tidy(section: str) -> str:
    return section.rstrip("\n") + "\n"


def write_publication(folder: Path, markdown: Mapping[str, str]) -> None:
    """README.md with the given sections in order of scenario name."""
    (folder / "README.md").write_text(
        MARKDOWN_HEADER + "\n".join(_tidy(markdown[name]) for name in sorted(markdown)),
        encoding="utf-8")
