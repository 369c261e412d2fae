"""Ctrl-C or a crashed job loses no finished job; a rerun resumes where it stopped."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import catch_sigint, controller_plugin, write_scenario

import vbench._host.plugins as plugins
from vbench._cli.cli import main
from vbench._engine.results import ResultStore
from vbench.api import Controller, ControllerContext, NoParams, StereoFrame

SLOW = """
[scenario]
name = "resume"
seeds = 6

[protocol.train]
iterations = {iterations}

[protocol.test]
enabled = false

[[controllers]]
name = "random"
"""


def finished(db: Path) -> dict[str, str | None]:
    if not db.exists():
        return {}
    with ResultStore(db) as store:
        return {run.job_key: run.finished_at for run in store.runs(status="finished")}


def children(pid: int) -> list[int]:
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        found += [int(child) for child in text]
    return found


def gone(pids: list[int], timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        alive = [p for p in pids if Path(f"/proc/{p}").exists()
                 and "zombie" not in Path(f"/proc/{p}/status").read_text().lower()]
        if not alive:
            return True
        time.sleep(0.2)
    return False


@pytest.mark.slow
@pytest.mark.parametrize(("jobs", "how"), [("1", "ctrl-c"), ("2", "ctrl-c"), ("2", "sigterm")])
def test_an_interrupted_run_keeps_finished_jobs_and_resumes(tmp_path: Path, jobs: str,
                                                            how: str) -> None:
    path = write_scenario(tmp_path, SLOW.format(iterations=200_000))  # ~4 s a job
    db = tmp_path / "r.db"
    command = [sys.executable, "-c", "from vbench._cli.cli import entry; entry()", "run", str(path),
               "--db", str(db), "--jobs", jobs, "--no-progress"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True, preexec_fn=catch_sigint)
    deadline = time.monotonic() + 120
    while not finished(db) and time.monotonic() < deadline:
        time.sleep(0.2)
    workers = children(process.pid)
    if how == "ctrl-c":
        os.killpg(process.pid, signal.SIGINT)  # Ctrl-C reaches the whole process group
    else:
        process.terminate()  # SIGTERM to the parent alone
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert gone(workers), "worker processes outlived the run"
    before = finished(db)
    assert 1 <= len(before) < 6
    rerun = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{len(before)} already finished" in rerun.stderr
    after = finished(db)
    assert len(after) == 6
    assert {key: after[key] for key in before} == before  # finished jobs were not rerun


class Flaky(Controller):
    """Crashes on its first step for seed 1, while ``broken`` is True."""

    broken = True

    def __init__(self, params: NoParams, context: ControllerContext) -> None:
        self.seed = context.seed.spawn_key

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        if Flaky.broken and self.seed == (1, 1):
            raise RuntimeError("flaky controller crashed")
        return 0.0


def test_a_crashing_job_fails_alone_and_is_retried_on_rerun(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    registry = plugins.load_registry([controller_plugin("flaky", flaky=Flaky)])
    monkeypatch.setattr(plugins, "_cached", {"default": registry})
    path = write_scenario(tmp_path, SLOW.format(iterations=200).replace("random", "flaky")
                          .replace("seeds = 6", "seeds = 3"))
    db = tmp_path / "r.db"
    assert main(["run", str(path), "--db", str(db)]) == 1
    err = capsys.readouterr().err
    assert "failed default / flaky / seed 1: RuntimeError: flaky controller crashed" in err
    assert "1 job(s) failed" in err and "Traceback" not in err
    with ResultStore(db) as store:
        (failed,) = store.runs(status="failed")
        assert "flaky controller crashed" in (failed.error or "")
        assert len(store.runs(status="finished")) == 2
    assert main(["results", "--db", str(db), "--status", "failed"]) == 0
    table = capsys.readouterr()
    assert "error" in table.out and "RuntimeError: flaky controller crashed" in table.out
    assert "vbench results --show" in table.err
    assert main(["results", "--db", str(db), "--show", failed.job_key[:8]]) == 0
    shown = capsys.readouterr().out
    assert shown.startswith(f"run {failed.id}: resume / default / flaky / seed 1: failed")
    assert "configuration:" in shown and '"label": "flaky"' in shown
    assert "Traceback (most recent call last)" in shown and "in act" in shown
    assert main(["results", "--db", str(db), "--show", "no-such-key"]) == 2
    assert "no run(s) match 'no-such-key'" in capsys.readouterr().err
    assert main(["results", "--db", str(db), "--scenario", "nosuch"]) == 2
    assert "no scenario named 'nosuch' (scenarios there: resume)" in capsys.readouterr().err
    before = finished(db)
    Flaky.broken = False
    try:
        assert main(["run", str(path), "--db", str(db)]) == 0
    finally:
        Flaky.broken = True
    assert "2 already finished" in capsys.readouterr().err
    after = finished(db)
    assert len(after) == 3 and {k: after[k] for k in before} == before
    capsys.readouterr()
    assert main(["results", "--db", str(db), "--cost", "--format", "json"]) == 0
    (cost,) = json.loads(capsys.readouterr().out)
    assert (cost["scenario"], cost["runs"]) == ("resume", 3) and cost["total_s"] > 0
    assert main(["results", "--db", str(db), "--cost", "--cpus", "3"]) == 0
    assert "on 3 CPU(s): at least" in capsys.readouterr().out


class Wild(Controller):
    """Returns NaN on its fifth step."""

    def __init__(self, params: NoParams, context: ControllerContext) -> None:
        self.steps = 0

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        self.steps += 1
        return float("nan") if self.steps == 5 else 0.5


def test_the_api_runs_in_process_plugins_and_a_nan_action_fails_its_job(
        tmp_path: Path) -> None:
    from rich.console import Console

    from vbench._engine.scenario import load_scenario
    from vbench._engine.scenario_run import run_scenario

    registry = plugins.load_registry([controller_plugin("wild", wild=Wild)])
    path = write_scenario(tmp_path, SLOW.format(iterations=200).replace("random", "wild")
                          .replace("seeds = 6", "seeds = 1"))
    with ResultStore(tmp_path / "r.db") as store:
        summary = run_scenario(load_scenario(path, registry), store, registry,
                               console=Console(quiet=True))
        assert summary.failed == 1
        (failed,) = store.runs(status="failed")
    assert "ComponentError: the controller returned a vergence change of nan" in failed.error


class Huge(Controller):
    """Asks for a million degrees every other step."""

    def __init__(self, params: NoParams, context: ControllerContext) -> None:
        self.steps = 0

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        self.steps += 1
        return 1e6 if self.steps % 2 else 0.0


def test_an_absurd_action_is_clipped_counted_and_warned_once(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    registry = plugins.load_registry([controller_plugin("huge", huge=Huge)])
    monkeypatch.setattr(plugins, "_cached", {"default": registry})
    path = write_scenario(tmp_path, SLOW.format(iterations=200).replace("random", "huge")
                          .replace("seeds = 6", "seeds = 1"))
    assert main(["run", str(path), "--db", str(tmp_path / "r.db"), "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert err.count("warning") == 1
    assert "asked 100 time(s) for a vergence change wider than the whole range (up to 1e+06 " \
           "deg)" in err
    with ResultStore(tmp_path / "r.db") as store:
        (run,) = store.runs()
    assert run.metrics["train_clipped_actions"] == 100.0
    assert run.metrics["train_actions_beyond_range"] == 100.0
