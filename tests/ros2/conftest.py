"""Fixtures of the ROS 2 tests: a shared simulated head, or one of a test's own.

Needs the ``[ros2]`` extra (the tests skip, naming it, without rclpy).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:  # imported in the fixtures: without rclpy the test modules skip first
    from ros2_rig import HeadSim


# module, not session: the sim goes away with its tests instead of publishing through the
# rest of the suite
@pytest.fixture(scope="module")
def shared_sim(tmp_path_factory: pytest.TempPathFactory) -> Iterator[HeadSim]:
    """A simulated head for the tests that leave it as they found it."""
    from ros2_rig import processes, start_head

    started = processes(tmp_path_factory.mktemp("ros2-shared-sim"))
    try:
        yield start_head(started)
    finally:
        with contextlib.suppress(Exception):
            started.close()


@pytest.fixture
def sim(tmp_path: Path) -> Iterator[HeadSim]:
    """A simulated head of this test's own (to kill or stop parts of), on its own domain."""
    from ros2_rig import processes, start_head

    started = processes(tmp_path / "sim-logs")
    try:
        yield start_head(started)
    finally:
        with contextlib.suppress(Exception):
            started.close()
