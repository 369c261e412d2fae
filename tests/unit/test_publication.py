"""A published leaderboard splits into sections by scenario and writes back unchanged."""

from __future__ import annotations

import shutil
from pathlib import Path

from support import REPO

from vbench.publication import published_sections, write_publication


def test_the_published_leaderboard_round_trips_byte_for_byte(tmp_path: Path) -> None:
    markdown, pages = published_sections(REPO / "leaderboard")
    assert "control" in markdown and set(markdown) == set(pages)
    write_publication(tmp_path, markdown, pages)
    for name in ("README.md", "index.html"):
        assert (tmp_path / name).read_bytes() == (REPO / "leaderboard" / name).read_bytes()


def test_sections_are_replaced_by_name_and_kept_in_order(tmp_path: Path) -> None:
    write_publication(tmp_path, {"b": "## b\n\nold\n"}, {"b": "<h2>b</h2>\nold"})
    markdown, pages = published_sections(tmp_path)
    markdown.update({"a&z": "## a&z\n\nnew\n", "b": "## b\n\nnew\n"})
    pages.update({"a&z": "<h2>a&amp;z</h2>\nnew", "b": "<h2>b</h2>\nnew"})
    write_publication(tmp_path, markdown, pages)
    assert (tmp_path / "README.md").read_text().endswith("## a&z\n\nnew\n\n## b\n\nnew\n")
    again = published_sections(tmp_path)
    assert list(again[0]) == ["a&z", "b"] and list(again[1]) == ["a&z", "b"]
    assert "old" not in (tmp_path / "index.html").read_text()


def test_files_vbench_did_not_write_are_not_read(tmp_path: Path) -> None:
    (tmp_path / "README.md").write_text("# my notes\n\n## not a scenario\n")
    assert published_sections(tmp_path) == ({}, {})
    shutil.copy(REPO / "leaderboard" / "index.html", tmp_path / "index.html")
    assert published_sections(tmp_path)[0] == {} and published_sections(tmp_path)[1]
