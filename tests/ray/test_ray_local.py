"""The ray executor on a local Ray (127.0.0.1): the kit's contract, bit-identical results
against the serial executor, Ctrl-C, and the errors a user sees before anything runs."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("ray", reason="needs the extra [ray]: pip install -e '.[ray]'")


from support import write_scenario

from vbench._cli.cli import main
from vbench._engine.job_run import execute
from vbench._engine.results import ResultStore
from vbench._engine.scenario import load_scenario
from vbench._host.plugins import default_registry
from vbench.api import ComponentError, ExecutorContext, JobOutcome
from vbench.testing import check_executor
from vbench_ray import RayExecutor, RayParams

SCENARIO = """
[scenario]
name = "{name}"
seeds = 2
seed = 7

[backend]
name = "planar"

[protocol.train]
iterations = {iterations}

[protocol.test]
iterations = 200

[[controllers]]
name = "random"
"""
AEC = """
[[controllers]]
name = "aec"
params = { bases = 48, coarse_levels = 1 }
"""


def snapshot(db: Path) -> dict[tuple[str, int], tuple[dict[str, float], dict[str, bytes]]]:
    """Every stored run's metrics and series (as bytes), by controller and seed."""
    with ResultStore(db) as store:
        runs = store.runs()
        assert all(run.status == "finished" for run in runs), [r.error for r in runs]
        return {(run.controller, run.seed_index): (
            run.metrics, {name: store.series(run.id, name).tobytes()
                          for name in store.series_names(run.id)}) for run in runs}


def test_the_kit_passes_on_a_local_ray() -> None:
    report = check_executor("ray")
    assert "runs every job once" in report.passed and "relays progress" in report.passed


def test_a_real_scenario_gives_the_serial_executor_s_numbers(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(name="ray", iterations=300) + AEC)
    assert main(["run", str(path), "--db", str(tmp_path / "serial.db"), "--no-progress"]) == 0
    assert main(["run", str(path), "--db", str(tmp_path / "ray.db"), "--no-progress",
                 "--executor", "ray", "--jobs", "2"]) == 0
    serial, ray = snapshot(tmp_path / "serial.db"), snapshot(tmp_path / "ray.db")
    assert len(serial) == 4 and ray == serial
    with ResultStore(tmp_path / "ray.db") as store:  # the AEC's state came back too
        run = next(r for r in store.runs() if r.controller == "aec")
        assert "controller_state" in set(store.artifact_names(run.id))


def test_ctrl_c_hands_back_what_finished_and_cancels_the_rest(tmp_path: Path) -> None:
    registry = default_registry()
    short = load_scenario(write_scenario(tmp_path, SCENARIO.format(
        name="short", iterations=200), "a.toml"), registry).jobs()
    long = load_scenario(write_scenario(tmp_path, SCENARIO.format(
        name="long", iterations=2_000_000), "b.toml"), registry).jobs()
    outcomes: list[JobOutcome] = []
    progress: set[str] = set()

    def on_progress(key: str, phase: str, done: int, total: int) -> None:
        progress.add(key)
        if "interrupting" in progress:
            return  # one Ctrl-C
        if {job.key for job in long} <= progress and len(outcomes) == len(short):
            progress.add("interrupting")
            threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT)).start()

    executor = RayExecutor(RayParams(), ExecutorContext(workers=2))
    started = time.monotonic()
    # Python ignores SIGINT when started with it ignored (a shell's background job): take it
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            executor.run(iter(short + long), execute, outcomes.append, on_progress)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert "interrupting" in progress
    assert sorted(o.key for o in outcomes) == sorted(job.key for job in short)
    assert all(o.error is None for o in outcomes)
    assert time.monotonic() - started < 60  # a long job alone runs for minutes


def test_nothing_to_run_starts_no_ray() -> None:
    RayExecutor(RayParams(address="127.0.0.1:9"), ExecutorContext()).run(
        iter([]), execute, lambda outcome: None, lambda *message: None)


def test_an_address_where_no_head_listens_is_a_clear_error(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(name="ray", iterations=200))
    with pytest.raises(ComponentError, match=r"no Ray head answers at 127\.0\.0\.1:9"):
        RayExecutor(RayParams(address="127.0.0.1:9"), ExecutorContext()).run(
            iter(load_scenario(path, default_registry()).jobs()), execute,
            lambda outcome: None, lambda *message: None)


def test_parameters_are_checked_before_the_store_is_opened(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(name="ray", iterations=200))
    db = tmp_path / "r.db"
    code = main(["run", str(path), "--db", str(db), "--executor", "ray",
                 "--executor-param", "address=nowhere"])
    assert code == 2 and not db.exists()
    assert "expected 'auto', 'ray://HOST:PORT' or 'HOST:PORT'" in capsys.readouterr().err


def test_without_ray_installed_the_executor_says_what_to_install(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    (tmp_path / "ray.py").write_text("raise ImportError(\"No module named 'ray'\")\n")
    monkeypatch.syspath_prepend(tmp_path)  # the spawned driver process gets this path
    path = write_scenario(tmp_path, SCENARIO.format(name="ray", iterations=200))
    with pytest.raises(ComponentError, match=r"pip install 'vbench\[ray\]'"):
        RayExecutor(RayParams(), ExecutorContext()).run(
            iter(load_scenario(path, default_registry()).jobs()), execute,
            lambda outcome: None, lambda *message: None)


@pytest.mark.parametrize("address", ["auto", "ray://head:10001", "10.0.0.5:6379",
                                     "[::1]:6379", "localhost:6379"])
def test_the_address_forms_ray_takes_are_accepted(address: str) -> None:
    assert RayParams(address=address).address == address


@pytest.mark.parametrize("address", ["nowhere", "head:0", "head:99999", "http://head:6379",
                                     "ray://head"])
def test_other_addresses_are_refused(address: str) -> None:
    with pytest.raises(ValueError, match="expected 'auto'"):
        RayParams(address=address)
