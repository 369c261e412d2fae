"""The built wheel, installed in a fresh venv, lists and runs shipped scenarios by name
from an empty folder (its dependencies come from this venv's site-packages, by a .pth)."""

from __future__ import annotations

import json
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
from support import REPO, SCENARIOS

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps",
                    "--no-build-isolation", str(REPO), "-w", str(out)], check=True,
                   capture_output=True, timeout=300)
    (found,) = out.glob("vbench-*.whl")
    return found


@pytest.fixture(scope="module")
def fresh(wheel: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A venv with only the wheel installed in it; bin/ of that venv."""
    venv = tmp_path_factory.mktemp("venv")
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=120)
    python = venv / "bin" / "python"
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig."
                              "get_paths()['purelib'])"], capture_output=True, text=True,
                             check=True).stdout.strip()
    Path(purelib, "deps-from-the-test-venv.pth").write_text(
        sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install",
                    "--quiet", "--no-deps", str(wheel)], check=True, capture_output=True,
                   timeout=300)
    return venv / "bin"


def test_the_wheel_carries_every_shipped_scenario(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {f"vbench/_shipping/scenarios/{p.name}" for p in SCENARIOS.glob("*.toml")} <= names
    assert {"vbench/_shipping/cost_reference.json",
            "vbench/_shipping/submission.schema.json"} <= names


def test_an_installed_wheel_lists_and_runs_by_name_from_an_empty_folder(
        fresh: Path, tmp_path: Path) -> None:
    where = subprocess.run([str(fresh / "python"), "-c", "import vbench; print(vbench."
                            "__file__)"], cwd=tmp_path, capture_output=True, text=True,
                           check=True).stdout
    assert where.startswith(str(fresh.parent))  # the wheel's copy, not the checkout
    listed = subprocess.run([str(fresh / "vbench"), "scenarios", "--json"], cwd=tmp_path,
                            capture_output=True, text=True, timeout=300)
    assert listed.returncode == 0, listed.stderr
    names = {item["name"]: item for item in json.loads(listed.stdout)["scenarios"]}
    assert {"smoke", "control", "tilt_sweep", "paper", "beyond"} <= set(names)
    assert names["smoke"]["path"].startswith(str(fresh.parent))
    run = subprocess.run([str(fresh / "vbench"), "run", "smoke", "--set",
                          "protocol.train.iterations=300", "--set",
                          "protocol.test.iterations=100", "--no-progress"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "smoke: the shipped scenario 'smoke' (" + str(fresh.parent) in run.stderr
    assert "1 finished, 0 failed" in run.stderr
    assert (tmp_path / "results" / "vbench.db").is_file()
