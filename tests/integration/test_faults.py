"""Fault injection on real runs: a worker killed at random points, a database truncated
between runs, a full disk under the store. Each ends with a clear message and no
traceback, every finished job intact, and a rerun that completes the rest."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from support import write_scenario

from vbench._engine.results import ResultStore

SWEEP = """
[scenario]
name = "faults"
seeds = 6

[protocol.train]
iterations = {iterations}

[protocol.test]
iterations = 200

[[controllers]]
name = "random"
"""


def vbench(*args: str | Path, **kwargs: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "vbench", *map(str, args)],
                          capture_output=True, text=True, timeout=600, **kwargs)  # type: ignore[call-overload]


def stored(db: Path) -> dict[str, tuple[str, dict[str, float]]]:
    with ResultStore(db) as store:
        return {run.job_key: (run.status, run.metrics) for run in store.runs()}


def workers_of(pid: int) -> list[int]:
    """The pool workers among the children of ``pid`` (threads and children may end while
    /proc is read: those are skipped)."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            children = (task / "children").read_text().split()
        except FileNotFoundError:
            continue
        for child in children:
            try:
                command = Path(f"/proc/{child}/cmdline").read_bytes()
            except FileNotFoundError:
                continue
            if b"multiprocessing.spawn" in command and b"resource_tracker" not in command:
                found.append(int(child))
    return found


def wait_for_workers(parent: subprocess.Popen[str], count: int = 2,
                     timeout: float = 120.0) -> None:
    """Until the run's pool has ``count`` workers (polled, so a busy machine only waits)."""
    deadline = time.monotonic() + timeout
    while len(workers_of(parent.pid)) < count:
        assert parent.poll() is None, "the run ended before its workers started"
        assert time.monotonic() < deadline, f"no {count} workers after {timeout:.0f} s"
        time.sleep(0.05)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[str, dict]]:
    folder = tmp_path_factory.mktemp("reference")
    path = write_scenario(folder, SWEEP.format(iterations=200_000))
    assert vbench("run", path, "--db", folder / "r.db", "--no-progress").returncode == 0
    return stored(folder / "r.db")


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(3))
def test_a_worker_killed_at_a_random_point_is_retried(seed: int, tmp_path: Path,
                                                     reference: dict) -> None:
    path = write_scenario(tmp_path, SWEEP.format(iterations=200_000))
    db = tmp_path / "r.db"
    parent = subprocess.Popen([sys.executable, "-m", "vbench", "run", str(path), "--db",
                               str(db), "--jobs", "2", "--no-progress"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    rng = np.random.default_rng(seed)
    wait_for_workers(parent)  # spawned workers take a while on a busy machine
    time.sleep(float(rng.uniform(0.5, 3.5)))  # then a random point of their jobs
    workers = workers_of(parent.pid)
    assert workers, "no worker to kill (the run ended too soon?)"
    os.kill(int(rng.choice(workers)), signal.SIGKILL)
    _, err = parent.communicate(timeout=600)
    assert parent.returncode == 0 and "Traceback" not in err, err
    assert stored(db) == reference  # the killed job ran again, with the same numbers


@pytest.mark.slow
def test_a_truncated_database_is_a_clear_error_and_an_emptied_one_starts_afresh(
        tmp_path: Path, reference: dict) -> None:
    path = write_scenario(tmp_path, SWEEP.format(iterations=200_000))
    db = tmp_path / "r.db"
    assert vbench("run", path, "--db", db, "--no-progress", "--set",
                  "scenario.seeds=3").returncode == 0
    with ResultStore(db) as store:  # fold the WAL into the file, as after a clean exit
        store._db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    size = db.stat().st_size
    with db.open("r+b") as handle:
        handle.truncate(size // 2)
    damaged = vbench("run", path, "--db", db, "--no-progress")
    assert damaged.returncode in (1, 2), damaged.stderr
    assert "Traceback" not in damaged.stderr
    assert str(db) in damaged.stderr and ("move it aside" in damaged.stderr
                                          or "not a usable" in damaged.stderr)
    db.write_bytes(b"")  # emptied: a new database, every job runs
    rerun = vbench("run", path, "--db", db, "--no-progress")
    assert rerun.returncode == 0, rerun.stderr
    assert stored(db) == reference


@pytest.fixture
def small_disk(tmp_path: Path) -> object:
    """A 600 KB tmpfs (root only, as CI runs)."""
    mount = tmp_path / "disk"
    mount.mkdir()
    result = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=600k", "tmpfs", str(mount)],
                            capture_output=True, text=True)
    assert result.returncode == 0, f"cannot mount a tmpfs: {result.stderr}"
    yield mount
    subprocess.run(["umount", "-l", str(mount)], check=False)


@pytest.mark.slow
def test_a_full_disk_ends_the_run_clearly_and_a_rerun_completes(
        tmp_path: Path, small_disk: Path) -> None:
    path = write_scenario(tmp_path, SWEEP.format(iterations=40_000))  # ~150 KB a run
    serial = tmp_path / "serial.db"
    assert vbench("run", path, "--db", serial, "--no-progress").returncode == 0
    reference = stored(serial)
    db = small_disk / "r.db"
    full = vbench("run", path, "--db", db, "--no-progress")
    assert full.returncode == 1, full.stderr
    assert "Traceback" not in full.stderr
    assert f"{db}: cannot store the result of" in full.stderr and "free some space" in \
        full.stderr
    before = {key: value for key, value in stored(db).items() if value[0] == "finished"}
    assert 1 <= len(before) < 6
    assert before == {key: reference[key] for key in before}  # intact
    roomy = tmp_path / "roomy"
    shutil.copytree(small_disk, roomy)  # moved to a disk with room
    rerun = vbench("run", path, "--db", roomy / "r.db", "--no-progress")
    assert rerun.returncode == 0, rerun.stderr
    assert f"{len(before)} already finished" in rerun.stderr
    assert stored(roomy / "r.db") == reference
