"""Speed through ROS 2 (Fast DDS on loopback) against `vbench ros2 sim`.

Run with ``pytest tests/benchmarks/test_ros2_speed.py --benchmark-enable``:

- ``test_stereo_pairs_through_dds``: 320x240 rgb8 pairs received and paired by the
  backend's node, the sim publishing as fast as its joint states come (1,000/s, at most
  500 pairs/s): the mean is the time per pair;
- ``test_command_to_image``: one ``set_vergence`` of 0.5 deg: the command, the joint
  state that shows it reached, and the first stereo pair stamped after it (the sim as
  by default: 250 joint states/s, at most 100 pairs/s, eyes at 100 deg/s);
- ``test_aec_iteration[planar|ros2]``: one AEC training iteration (as in
  test_aec_speed.py) directly on planar and through the ros2 backend and that sim.

No wall-clock assert; needs the ``[ros2]`` extra.
"""

from __future__ import annotations

import contextlib
import itertools
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="needs the [ros2] extra: pip install 'vbench[ros2]'")

from ros2_rig import HeadSim, processes, start_head
from test_aec_speed import training_loop
from threadpoolctl import threadpool_limits

from vbench._host.plugins import Registry
from vbench.api import Backend, Texture
from vbench_ros2.backend import Ros2Backend
from vbench_ros2.cameras import pair_after
from vbench_ros2.params import Ros2Params

pytestmark = pytest.mark.robot  # a real sim over DDS: -m robot


@pytest.fixture
def fast_sim(tmp_path: Path) -> Iterator[HeadSim]:
    """The sim as fast as it goes (only the pairs' test: gone before the others run)."""
    started = processes(tmp_path / "logs")
    try:
        yield start_head(started, "--fps", "500", "--rate", "1000")
    finally:
        with contextlib.suppress(Exception):
            started.close()


@pytest.fixture(scope="module")
def default_sim(tmp_path_factory: pytest.TempPathFactory) -> Iterator[HeadSim]:
    started = processes(tmp_path_factory.mktemp("ros2-bench-default"))
    try:
        yield start_head(started, "--fps", "100", "--rate", "250")
    finally:
        with contextlib.suppress(Exception):
            started.close()


@pytest.fixture
def ros2(fast_sim: HeadSim) -> Iterator[Ros2Backend]:
    backend = Ros2Backend(Ros2Params(**fast_sim.params(timeout_s=5.0)))
    yield backend
    backend.close()


@pytest.fixture
def ros2_default(default_sim: HeadSim) -> Iterator[Ros2Backend]:
    backend = Ros2Backend(Ros2Params(**default_sim.params(timeout_s=5.0)))
    yield backend
    backend.close()


@pytest.mark.benchmark(group="ros2-dds")
def test_stereo_pairs_through_dds(benchmark, ros2: Ros2Backend) -> None:  # type: ignore[no-untyped-def]
    ros2.set_stimulus(Texture("noise", np.random.default_rng(0).random((256, 256),
                                                                       dtype=np.float32)), 1.0)
    link = ros2._link
    assert link is not None
    last = [0.0]

    def next_pair() -> None:
        pair_after(link, last[0], 0.0, 5.0, 320, 240)
        left = link.frames["left"]
        assert left is not None
        last[0] = left.stamp_s

    benchmark.pedantic(next_pair, rounds=500, warmup_rounds=20)


@pytest.mark.benchmark(group="ros2-dds")
def test_command_to_image(benchmark, ros2_default: Ros2Backend) -> None:  # type: ignore[no-untyped-def]
    ros2 = ros2_default
    ros2.set_stimulus(Texture("noise", np.random.default_rng(0).random((256, 256),
                                                                       dtype=np.float32)), 1.0)
    ros2.set_vergence(5.0)
    targets = itertools.cycle((5.5, 5.0))
    benchmark.pedantic(lambda: ros2.set_vergence(next(targets)), rounds=200, warmup_rounds=10)


@pytest.fixture(params=["planar", "ros2"])
def aec_backend(request: pytest.FixtureRequest, registry: Registry,
                tmp_path: Path) -> Iterator[Backend]:
    if request.param == "planar":
        spec = registry.get("backend", "planar")
        seed = np.random.SeedSequence(0)
        from vbench.api import BackendContext

        built: Backend = spec.factory(spec.validate({}),
                                      BackendContext(np.random.default_rng(seed), seed))
        yield built
        built.close()
    else:
        sim = request.getfixturevalue("default_sim")
        backend = Ros2Backend(Ros2Params(**sim.params(timeout_s=5.0)))
        yield backend
        backend.close()


@pytest.mark.benchmark(group="ros2-aec")
def test_aec_iteration(benchmark, aec_backend: Backend, natural) -> None:  # type: ignore[no-untyped-def]
    with threadpool_limits(limits=1):
        _, _, step = training_loop(aec_backend, natural, 50)
        benchmark.pedantic(step, rounds=300, warmup_rounds=10)
