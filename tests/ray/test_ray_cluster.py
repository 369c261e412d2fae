"""The ray executor joining a real two-node cluster on 127.0.0.1 (``vbench run --executor
ray --executor-param address=...``), and its faults: a worker process killed mid-job, a
plugin that raises, the head node gone mid-run.

The example plugin (tests/data/vbench-example-plugin, controller ``steady``) is
pip-installed into a folder of its own that is on PYTHONPATH for the cluster's nodes and
for ``vbench run`` alone: the main environment is left as it is.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

pytest.importorskip("ray", reason="needs the extra [ray]: pip install -e '.[ray]'")


from ray_cluster import Cluster, cluster
from support import write_scenario
from test_ray_local import snapshot

from vbench._cli.cli import main
from vbench._engine.results import ResultStore

EXAMPLE = Path(__file__).resolve().parents[1] / "data" / "vbench-example-plugin"

SCENARIO = """
[scenario]
name = "ray-cluster"
seeds = {seeds}
seed = 3

[backend]
name = "planar"

[protocol.train]
iterations = {iterations}

[protocol.test]
iterations = 500

[[controllers]]
name = "random"
"""


@pytest.fixture(scope="module")
def plugin_env(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """The environment of the nodes and of ``vbench run``: the example plugin on its path."""
    target = tmp_path_factory.mktemp("site")
    source = tmp_path_factory.mktemp("src") / EXAMPLE.name  # pip builds in the source tree
    shutil.copytree(EXAMPLE, source, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--no-build-isolation", "--target", str(target), str(source)],
                   check=True, capture_output=True, timeout=300)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(target), env.get("PYTHONPATH")) if p)
    env.pop("RAY_ADDRESS", None)
    return env


@pytest.fixture(scope="module")
def two_nodes(tmp_path_factory: pytest.TempPathFactory,
              plugin_env: dict[str, str]) -> Iterator[Cluster]:
    """A head and a second node, one CPU each; torn down (by process id) whatever happens."""
    yield from cluster(tmp_path_factory.mktemp("ray"), plugin_env)


class Run:
    """``vbench run`` in a process of its own, its log lines read as they come."""

    def __init__(self, env: dict[str, str], *args: str) -> None:
        self.process = subprocess.Popen([sys.executable, "-m", "vbench", "run", *args],
                                        stderr=subprocess.PIPE, text=True, env=env)
        self.lines: list[str] = []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self) -> None:
        assert self.process.stderr is not None
        for line in self.process.stderr:
            self.lines.append(line)

    def wait_for(self, text: str, timeout_s: float = 90.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not any(text in line for line in self.lines):
            assert self.process.poll() is None, self.log
            assert time.monotonic() < deadline, f"no {text!r} in:\n{self.log}"
            time.sleep(0.05)

    def end(self, timeout_s: float = 180.0) -> int:
        try:
            code = self.process.wait(timeout=timeout_s)
        finally:
            self.process.kill()
            self.reader.join(timeout=5)
        return code

    @property
    def log(self) -> str:
        return "".join(self.lines)


def ray_run(env: dict[str, str], address: str, path: Path, db: Path, *extra: str) -> Run:
    return Run(env, str(path), "--db", str(db), "--executor", "ray", "--executor-param",
               f"address={address}", *extra)


def serial(path: Path, db: Path) -> dict[tuple[str, int], tuple[dict[str, float],
                                                              dict[str, bytes]]]:
    assert main(["run", str(path), "--db", str(db), "--no-progress"]) == 0
    return snapshot(db)


def test_a_worker_killed_mid_job_is_retried_to_the_same_numbers(
        two_nodes: Cluster, plugin_env: dict[str, str], tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=2, iterations=300_000))
    run = ray_run(plugin_env, two_nodes.address, path, tmp_path / "ray.db")
    try:
        run.wait_for("started ")  # a job's progress reached the driver
        deadline = time.monotonic() + 30
        while not (tasks := two_nodes.task_processes()):
            assert time.monotonic() < deadline, run.log
            time.sleep(0.05)
        os.kill(tasks[0], signal.SIGKILL)
        assert run.end() == 0, run.log
    finally:
        run.end(timeout_s=1)
    assert "2 finished, 0 failed" in run.log
    assert snapshot(tmp_path / "ray.db") == serial(path, tmp_path / "serial.db")


def test_a_job_whose_plugin_raises_or_kills_its_worker_fails_alone(
        two_nodes: Cluster, plugin_env: dict[str, str], tmp_path: Path) -> None:
    text = SCENARIO.format(seeds=1, iterations=2000) + (
        '\n[[controllers]]\nname = "steady"\nparams = { step_deg = 0.5, crash_at = 300 }\n'
        '\n[[controllers]]\nname = "steady"\nlabel = "dies"\nparams = { die_at = 300 }\n')
    path = write_scenario(tmp_path, text)
    db = tmp_path / "ray.db"
    run = ray_run(plugin_env, two_nodes.address, path, db, "--no-progress")
    assert run.end() == 1, run.log  # RunFailed: a job failed
    assert "1 finished, 2 failed" in run.log and "Traceback" not in run.log
    with ResultStore(db) as store:
        runs = {run.controller: run for run in store.runs()}
    assert runs["random"].status == "finished"
    assert runs["steady"].status == runs["dies"].status == "failed"
    assert "crashed on purpose at step 300" in (runs["steady"].error or "")
    # os._exit in the job, on its first run and on Ray's retry (max_retries = 1)
    assert "a Ray worker process died while running this job, 2 time(s)" in (
        runs["dies"].error or ""), runs["dies"].error


def test_the_head_gone_mid_run_is_a_clear_error_and_a_rerun_completes(
        two_nodes: Cluster, plugin_env: dict[str, str], tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=4, iterations=200_000))
    db = tmp_path / "ray.db"
    run = ray_run(plugin_env, two_nodes.address, path, db, "--executor-param",
                  "head_timeout_s=3")
    try:
        run.wait_for("done ")
        two_nodes.nodes[0].kill()  # the head: its GCS, raylet and workers
        assert run.end() == 2, run.log
    finally:
        run.end(timeout_s=1)
    # vbench saw the head silent, or Ray ended the driver process when its raylet died
    assert re.search(f"the Ray (driver process for the )?cluster at {two_nodes.address} "
                     f"(stopped answering|died)", run.log), run.log
    assert "Traceback" not in run.log
    with ResultStore(db) as store:
        kept = len(store.runs(status="finished"))
    assert 1 <= kept < 4
    fresh = Cluster(tmp_path, plugin_env)
    try:
        fresh.start_head(cpus=2)
        rerun = ray_run(plugin_env, fresh.address, path, db, "--no-progress")
        assert rerun.end() == 0, rerun.log
        assert f"{4 - kept} finished, 0 failed, {kept} skipped" in rerun.log
    finally:
        fresh.stop()
    assert snapshot(db) == serial(path, tmp_path / "serial.db")
