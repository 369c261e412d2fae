"""The conformance kit over every built-in component (one test each), and through its
pytest plugin."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from vbench._host.plugins import ComponentSpec, default_registry
from vbench.testing import check_component

#: Built-in components that need a running robot: tests/icub checks them against the
#: simulated iCub on a real YARP network, tests/ros2 against the simulated head on ROS 2.
NEED_A_ROBOT = {("backend", "icub"), ("backend", "ros2")}
BUILT_IN = [spec for kind in ("backend", "perturbation", "controller", "texture_set",
                              "executor")
            for spec in (default_registry().components[kind][name]  # type: ignore[index]
                         for name in default_registry().names(kind))  # type: ignore[arg-type]
            if default_registry().plugins[spec.plugin].distribution == "vbench"
            and (spec.kind, spec.name) not in NEED_A_ROBOT]


@pytest.fixture(scope="module")
def image_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("images")
    rng = np.random.default_rng(0)
    for index in range(2):
        Image.fromarray((rng.random((200, 260)) * 255).astype(np.uint8)).save(
            folder / f"{index}.png")
    return folder


def test_every_kind_has_built_ins() -> None:
    assert {spec.kind for spec in BUILT_IN} == {"backend", "perturbation", "controller",
                                                "texture_set", "executor"}


#: Components whose package comes with an extra: skipped, naming it, where it is missing.
NEED_AN_EXTRA = {"mujoco": "mujoco", "pybullet": "pybullet", "ray": "ray"}


def _case(spec: ComponentSpec) -> Any:
    marks = [pytest.mark.cluster] if spec.name == "ray" else []  # a local Ray cluster
    module = NEED_AN_EXTRA.get(spec.name)
    if module is not None and importlib.util.find_spec(module) is None:
        marks.append(pytest.mark.skip(reason=f"needs the extra [{module}]: "
                                             f"pip install -e '.[{module}]'"))
    return pytest.param(spec, marks=marks, id=f"{spec.kind}:{spec.name}")


@pytest.mark.parametrize("spec", [_case(s) for s in BUILT_IN])
def test_a_built_in_component_conforms(spec: ComponentSpec, image_folder: Path) -> None:
    params = {"path": str(image_folder)} if spec.name == "folder" else None
    report = check_component(spec, params=params)
    assert len(report.passed) >= 5, report


def test_the_pytest_plugin_checks_a_plugin_by_name(tmp_path: Path) -> None:
    result = subprocess.run([sys.executable, "-m", "pytest", "--vbench-plugin", "perturbations",
                             "-q", "-p", "no:cacheprovider"], cwd=tmp_path, capture_output=True,
                            text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "5 passed" in result.stdout
    result = subprocess.run([sys.executable, "-m", "pytest", "--vbench-plugin", "no-such",
                             "-q", "-p", "no:cacheprovider"], cwd=tmp_path, capture_output=True,
                            text=True, timeout=300)
    assert result.returncode != 0 and "no plugin named 'no-such'" in result.stdout + result.stderr
