"""The code stays ruff-clean, and the core passes mypy --strict."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import pytest
from support import REPO


def run(*command: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", *command], cwd=REPO, capture_output=True,
                          text=True, timeout=600)


def test_ruff() -> None:
    result = run("ruff", "check", "--quiet", ".")
    assert result.returncode == 0, result.stdout + result.stderr


#: What mypy reads the types of, beyond the core's dependencies, and the extra of each.
TYPED_EXTRAS = {"gymnasium": "gym", "ray": "ray"}


def test_mypy_strict_on_the_core() -> None:
    for module, extra in TYPED_EXTRAS.items():
        if importlib.util.find_spec(module) is None:
            pytest.skip(f"mypy checks against {module}: needs the extra [{extra}]")
    result = run("mypy")
    assert result.returncode == 0, result.stdout + result.stderr
