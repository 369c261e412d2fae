"""The documentation site builds with `mkdocs build --strict`: a broken link, anchor or
API reference fails it (extra `docs`; CI installs it)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from support import REPO

pytest.importorskip("mkdocs", reason="needs the extra 'docs' (pip install -e '.[docs]')")
pytest.importorskip("mkdocstrings", reason="needs the extra 'docs' (pip install -e '.[docs]')")


@pytest.mark.slow
def test_the_site_builds_strictly_with_the_api_reference(tmp_path: Path) -> None:
    site = tmp_path / "site"
    built = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                            str(site)], cwd=REPO, capture_output=True, text=True, timeout=600,
                           env={**os.environ, "NO_MKDOCS_2_WARNING": "1"})
    assert built.returncode == 0, built.stderr[-3000:]
    api = (site / "reference" / "api" / "index.html").read_text(encoding="utf-8")
    assert "vbench.api.Controller" in api and "vbench.api.Params" in api
    assert "check_controller" in (site / "reference" / "testing" / "index.html").read_text()
    assert (site / "repo" / "leaderboard" / "index.html").is_file()  # the published board
    assert (site / "repo" / "scenarios" / "control.toml").is_file()
    home = (site / "index.html").read_text(encoding="utf-8")
    assert 'href="repo/leaderboard/"' in home
