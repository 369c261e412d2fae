"""The SQLite results store: runs, upserts, series and artifacts survive a reopen."""

from __future__ import annotations

import sqlite3
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vbench._engine.jobs import JobOrigin, JobResult, JobSpec
from vbench._engine.results import SCHEMA_VERSION, ResultStore
from vbench._engine.scenario import build_scenario
from vbench._host.plugins import default_registry
from vbench.errors import VbenchError

SOURCE = JobOrigin("s.toml", None)


def make_job(seed: int = 0) -> JobSpec:
    scenario = build_scenario({"scenario": {"name": "demo", "seed": 7, "seeds": 2},
                               "controllers": [{"name": "random"}]}, default_registry())
    return scenario.jobs()[seed]


def result(metrics: dict[str, float] | None = None, series: dict[str, np.ndarray] | None = None,
           artifacts: dict[str, bytes] | None = None) -> JobResult:
    return JobResult(metrics or {}, series or {}, artifacts or {}, {}, 0.1)


def test_a_finished_run_round_trips(tmp_path: Path) -> None:
    db = tmp_path / "sub" / "r.db"
    series = {"train/error": np.linspace(-3, 3, 1000).astype(np.float32)}
    with ResultStore(db) as store:
        assert store.finished_keys() == set()
        store.record_finished(make_job(), JobResult(
            {"ame_final": 0.5}, series, {"state": b"\x00\x01"}, {"vbench": "0.1"}, 1.5,
            {"train_s": 1.2}), JobOrigin("s.toml", "abc"))
    with ResultStore(db) as store:
        assert store.finished_keys() == {make_job().key}
        (run,) = store.runs()
        assert (run.scenario, run.condition, run.controller, run.backend, run.seed_index,
                run.status) == ("demo", "default", "random", "planar", 0, "finished")
        assert run.metrics == {"ame_final": 0.5} and run.git_revision == "abc"
        assert run.timing == {"train_s": 1.2}
        assert (run.config.root_seed, run.config.seed_index) == (7, 0)
        assert run.config.form() == make_job().canonical() and run.config.key == run.job_key
        np.testing.assert_array_equal(store.series(run.id, "train/error"),
                                      series["train/error"])
        assert store.series_names(run.id) == ["train/error"]
        assert store.artifact(run.id, "state") == b"\x00\x01"
        with pytest.raises(VbenchError, match="no series"):
            store.series(run.id, "nope")


def test_a_failed_run_is_replaced_when_it_finishes(tmp_path: Path) -> None:
    with ResultStore(tmp_path / "r.db") as store:
        store.record_failed(make_job(), SOURCE, "RuntimeError: x", "tb")
        (failed,) = store.runs(status="failed")
        assert failed.error == "RuntimeError: x"
        store.record_finished(make_job(), result({"m": 1.0}), SOURCE)
        (run,) = store.runs()
        assert run.status == "finished" and run.error is None and run.id == failed.id


def test_runs_filter_by_scenario_and_status(tmp_path: Path) -> None:
    with ResultStore(tmp_path / "r.db") as store:
        store.record_finished(make_job(0), result(), SOURCE)
        store.record_failed(make_job(1), SOURCE, "e", None)
        assert len(store.runs(scenario="demo")) == 2
        assert store.runs(scenario="other") == []
        assert [r.job_key for r in store.runs(status="finished")] == [make_job(0).key]


def test_a_file_that_is_not_a_database_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.db"
    path.write_text("not sqlite" * 100)
    with pytest.raises(VbenchError, match="not a usable vbench results database"):
        ResultStore(path)


def test_another_schema_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "r.db"
    ResultStore(path).close()
    with sqlite3.connect(path) as db:
        db.execute("UPDATE meta SET value = '99' WHERE key = 'schema'")
    with pytest.raises(VbenchError, match="schema 99"):
        ResultStore(path)


def test_a_failed_attempt_drops_what_an_earlier_one_left(tmp_path: Path) -> None:
    with ResultStore(tmp_path / "r.db") as store:
        run_id = store.record_finished(make_job(), result(
            {"m": 1.0}, {"x": np.zeros(3, np.float32)}, {"a": b"1"}), SOURCE)
        store.record_failed(make_job(), SOURCE, "boom", None)
        (run,) = store.runs()
        assert run.status == "failed" and run.metrics == {}
        assert store.series_names(run_id) == [] and list(store.artifact_names(run_id)) == []


def test_a_database_another_process_is_creating_opens(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """Two processes create one file: the other writes the schema row just before we do."""
    path = tmp_path / "r.db"
    connect = sqlite3.connect
    raced = []

    def racing_connect(*args: Any, **kwargs: Any) -> sqlite3.Connection:
        connection = connect(*args, **kwargs)

        def before(statement: str) -> None:
            if statement.lstrip().upper().startswith("INSERT") and "meta" in statement:
                with connect(path) as other:
                    other.execute("INSERT INTO meta VALUES ('schema', ?)",
                                  (str(SCHEMA_VERSION),))
                raced.append(statement)

        connection.set_trace_callback(before)
        return connection

    monkeypatch.setattr(sqlite3, "connect", racing_connect)
    ResultStore(path).close()
    monkeypatch.undo()
    assert len(raced) == 1  # the other insert did happen, first (sqlite hides its errors)
    with ResultStore(path) as store:
        assert store.finished_keys() == set()


def test_opening_an_existing_database_writes_nothing(tmp_path: Path) -> None:
    """Readers (results, leaderboard) must not wait for a running writer's lock."""
    path = tmp_path / "r.db"
    ResultStore(path).close()
    statements: list[str] = []
    with ResultStore(path) as store:
        store._db.set_trace_callback(statements.append)
        store._check_version()
    assert statements and not any(s.lstrip().upper().startswith("INSERT") for s in statements)


def test_a_database_under_a_file_is_a_clear_error(tmp_path: Path) -> None:
    (tmp_path / "plain").write_text("a file")
    with pytest.raises(VbenchError, match=r"plain is a file, not a directory"):
        ResultStore(tmp_path / "plain" / "sub" / "r.db")
