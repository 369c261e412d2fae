"""Several ``vbench run`` processes on one database split the work: jobs are claimed in the
store, so none runs twice, and the results are those of one serial run. A claim whose
process is gone is taken over; one held by a live process elsewhere is left alone."""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from support import write_scenario

from vbench._cli.cli import main
from vbench._engine.results import ResultStore

SCENARIO = """
[scenario]
name = "shared"
seeds = {seeds}

[protocol.train]
iterations = 200_000

[protocol.test]
iterations = 200

[[controllers]]
name = "random"
"""


def command(path: Path, db: Path) -> list[str]:
    return [sys.executable, "-m", "vbench", "run", str(path), "--db", str(db), "--no-progress"]


def contents(db: Path) -> dict[str, tuple[dict[str, float], bytes]]:
    with ResultStore(db) as store:
        return {run.job_key: (run.metrics, store.series(run.id, "train/error").tobytes())
                for run in store.runs(status="finished")}


@pytest.mark.slow
@pytest.mark.parametrize("processes", [2, 3])
def test_concurrent_runs_split_the_jobs(processes: int, tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=3 * processes))
    db = tmp_path / "shared.db"
    ResultStore(db).close()  # created once, before the race to use it
    started = [subprocess.Popen(command(path, db), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True) for _ in range(processes)]
    logs = []
    for process in started:
        _, err = process.communicate(timeout=600)
        assert process.returncode == 0, err
        logs.append(err)
    ran = [title for log in logs for title in re.findall(r"^done (\S+ / \S+ / seed \d+)", log,
                                                         re.M)]
    assert len(ran) == 3 * processes and len(set(ran)) == len(ran), logs
    assert sum(1 for log in logs if "done " in log) >= 2, "one process did everything"
    serial = tmp_path / "serial.db"
    assert main(["run", str(path), "--db", str(serial), "--no-progress"]) == 0
    assert contents(db) == contents(serial)
    with ResultStore(db) as store:
        assert store.claims() == []


def first_key(path: Path, db: Path) -> str:
    from vbench._engine.scenario import load_scenario
    from vbench._host.plugins import default_registry

    return load_scenario(path, default_registry()).jobs()[0].key


def test_a_claim_of_a_dead_process_is_taken_over(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=2).replace("200_000", "2000"))
    db = tmp_path / "r.db"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    with ResultStore(db) as store:
        store._db.execute("INSERT INTO claims VALUES (?, ?, ?, 'then', ?)",
                          (first_key(path, db), socket.gethostname(), dead.pid, time.time()))
        store._db.commit()
    assert main(["run", str(path), "--db", str(db), "--no-progress"]) == 0
    assert "2 finished" in capsys.readouterr().err


def test_a_live_claim_elsewhere_is_left_alone(tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=2).replace("200_000", "2000"))
    db = tmp_path / "r.db"
    key = first_key(path, db)
    with ResultStore(db) as store:
        store._db.execute("INSERT INTO claims VALUES (?, 'another-host', ?, 'now', ?)",
                          (key, os.getpid(), time.time()))
        store._db.commit()
    assert main(["run", str(path), "--db", str(db), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "1 finished" in err and "1 run by another process at the same time" in err
    with ResultStore(db) as store:
        assert key not in store.finished_keys()
        (claim,) = store.claims()
        assert claim[:2] == (key, "another-host")
        store._db.execute("UPDATE claims SET heartbeat = 0")  # silent for too long: stale
        store._db.commit()
    assert main(["run", str(path), "--db", str(db), "--no-progress"]) == 0
    with ResultStore(db) as store:
        assert key in store.finished_keys()


def test_a_claim_is_held_only_while_its_job_runs(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=1).replace("200_000", "2000"))
    db = tmp_path / "r.db"
    with ResultStore(db) as store:
        key = first_key(path, db)
        assert store.claim(key) and store.claim(key)  # a process may claim its own again
        assert store.claims()[0][:3] == (key, socket.gethostname(), os.getpid())
        store.release([key])
        assert store.claims() == []
    assert main(["run", str(path), "--db", str(db), "--no-progress"]) == 0
    with ResultStore(db) as store:
        assert store.claims() == [] and not store.claim(key)  # finished: nothing to claim
    assert np.isfinite(contents(db)[key][0]["ame_final"])
