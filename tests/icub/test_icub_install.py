"""``vbench icub install-yarp`` and where vbench finds its YARP."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from vbench_icub import install, yarp_env


def test_the_cached_build_is_found_and_reused(yarp_prefix: Path) -> None:
    assert yarp_prefix == yarp_env.prefix_path()
    assert yarp_prefix.parent == yarp_env.cache_root()
    assert yarp_prefix.name == yarp_env.recipe_hash()
    install.check_build(yarp_prefix)  # tools, bindings and device plugins are there
    result = subprocess.run([sys.executable, "-m", "vbench", "icub", "install-yarp"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == str(yarp_prefix)
    assert "already built" in result.stderr


def test_the_environment_points_at_the_build(yarp_prefix: Path) -> None:
    env = yarp_env.subprocess_env({"PATH": "/usr/bin"}, yarp_prefix)
    assert env["PATH"] == f"{yarp_prefix / 'bin'}:/usr/bin"
    assert env["YARP_DATA_DIRS"] == str(yarp_prefix / "share" / "yarp")
    assert env["PYTHONPATH"] == str(yarp_env.python_dir(yarp_prefix))
    yarp = yarp_env.import_yarp()
    assert Path(str(yarp.__file__)).parent == yarp_env.python_dir(yarp_prefix)


def test_the_recipe_hash_follows_the_recipe(tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    for name in yarp_env.RECIPE_FILES:
        (tmp_path / name).write_bytes((yarp_env.RECIPE_DIR / name).read_bytes())
    monkeypatch.setattr(yarp_env, "RECIPE_DIR", tmp_path)
    same = yarp_env.recipe_hash()
    (tmp_path / yarp_env.RECIPE_FILES[0]).write_text("# another recipe\n")
    assert same != yarp_env.recipe_hash()


def test_a_missing_build_says_what_to_run(tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    with pytest.raises(yarp_env.YarpNotInstalled, match="vbench icub install-yarp"):
        yarp_env.require_prefix()


def test_missing_debian_packages_are_named_with_the_command(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(install, "missing_apt_packages", lambda: ["swig", "libace-dev"])
    monkeypatch.setattr(os, "geteuid", lambda: 1000)
    with pytest.raises(install.InstallError,
                       match="apt-get install -y --no-install-recommends swig libace-dev"):
        install.ensure_apt_packages(lambda message: None)
