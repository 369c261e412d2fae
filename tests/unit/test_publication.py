"""A published leaderboard's README splits into sections by scenario and writes back."""

from __future__ import annotations

from pathlib import Path

from support import REPO

from vbench._reporting.publication import published_sections, write_publication


def test_the_published_leaderboard_round_trips_byte_for_byte(tmp_path: Path) -> None:
    markdown = published_sections(REPO / "leaderboard")
    assert "control" in markdown
    write_publication(tmp_path, markdown)
    assert (tmp_path / "README.md").read_bytes() == (REPO / "leaderboard" / "README.md"
                                                     ).read_bytes()


def test_sections_are_replaced_by_name_and_kept_in_order(tmp_path: Path) -> None:
    write_publication(tmp_path, {"b": "## b\n\nold\n"})
    markdown = published_sections(tmp_path)
    markdown.update({"a&z": "## a&z\n\nnew\n", "b": "## b\n\nnew\n"})
    write_publication(tmp_path, markdown)
    assert (tmp_path / "README.md").read_text() == ("# vbench leaderboard\n\n## a&z\n\nnew\n"
                                                    "\n## b\n\nnew\n")
    assert list(published_sections(tmp_path)) == ["a&z", "b"]


def test_a_readme_vbench_did_not_write_is_not_read(tmp_path: Path) -> None:
    (tmp_path / "README.md").write_text("# my notes\n\n## not a scenario\n")
    assert published_sections(tmp_path) == {}
