"""The results store: one embedded SQLite file.

A run row holds the job's identity (its key: a hash of the resolved config), the
full config (read back as a typed :class:`~vbench._engine.job_record.StoredJob`), the versions
of every plugin, the git revision, status (finished or failed), metrics and timing;
series (zlib-compressed arrays) and artifacts (files) hang off it. Every write commits
at once, so a crash loses no finished run. A job has a row once it has ended.

A job about to run is first claimed (table ``claims``: the claiming process's host and
pid, and a heartbeat it renews), so several ``vbench run`` processes on one database
split the work and run no job twice; a claim whose process is gone (dead pid on this
host, or a heartbeat older than :data:`STALE_AFTER_S`) is taken over.
"""

from __future__ import annotations

import json
import os
import socket
import sqlite3
import time
import zlib
from collections.abc import Iterator
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from vbench._engine.job_record import KEY_VERSION, KEY_VERSIONS, StoredJob, decode_job
from vbench._engine.jobs import JobOrigin, JobResult, JobSpec
from vbench._engine.schema import ProtocolConfig
from vbench.errors import VbenchError

SCHEMA_VERSION = 2
#: A claim whose heartbeat is older than this (seconds) belongs to a process presumed gone.
STALE_AFTER_S = 90.0
#: How long a write waits for another process's transaction (seconds).
LOCK_TIMEOUT_S = 60.0
SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY,
    job_key TEXT NOT NULL UNIQUE,
    scenario TEXT NOT NULL,
    scenario_file TEXT,
    condition_id TEXT NOT NULL,
    controller TEXT NOT NULL,
    controller_plugin TEXT,
    backend TEXT NOT NULL,
    seed_index INTEGER NOT NULL,
    root_seed INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('finished', 'failed')),
    config_json TEXT NOT NULL,
    metrics_json TEXT,
    versions_json TEXT,
    timing_json TEXT,
    git_revision TEXT,
    error TEXT,
    traceback TEXT,
    host TEXT,
    finished_at TEXT,
    duration_s REAL
);
CREATE INDEX IF NOT EXISTS runs_by_scenario ON runs (scenario, condition_id, controller);
CREATE TABLE IF NOT EXISTS series (
    run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
    name TEXT NOT NULL,
    dtype TEXT NOT NULL,
    length INTEGER NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (run_id, name)
);
CREATE TABLE IF NOT EXISTS claims (
    job_key TEXT PRIMARY KEY,
    host TEXT NOT NULL,
    pid INTEGER NOT NULL,
    claimed_at TEXT NOT NULL,
    heartbeat REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS artifacts (
    run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
    name TEXT NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (run_id, name)
);
"""


@dataclass(frozen=True)
class RunRow:
    """A run as stored."""

    id: int
    job_key: str
    scenario: str
    condition: str
    controller: str
    backend: str
    seed_index: int
    status: str
    metrics: dict[str, float]
    config: StoredJob
    versions: dict[str, str]
    timing: dict[str, float]
    git_revision: str | None
    error: str | None
    duration_s: float | None
    finished_at: str | None
    traceback: str | None = None
    host: str | None = None
    scenario_file: str | None = None

    @property
    def protocol(self) -> ProtocolConfig:
        """The run's protocol."""
        return self.config.protocol

    @property
    def trained(self) -> bool:
        """Whether the run had a training phase (a test-only run has none)."""
        return self.protocol.train.enabled


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _gone(host: str, pid: int, heartbeat: float, now: float) -> bool:
    """Whether a claim's process is gone: dead on this host, or silent too long."""
    if now - heartbeat > STALE_AFTER_S:
        return True
    if host != socket.gethostname():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        return False
    return False


class ResultStore:
    """Reads and writes runs in one SQLite database file; its jobs are keyed at
    ``key_version`` (a new file: :data:`~vbench._engine.job_record.KEY_VERSION`)."""

    key_version: int

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        blocking = next((p for p in reversed(self.path.parents) if p.exists() and not p.is_dir()),
                        None)
        if blocking is not None:
            raise VbenchError(f"{self.path}: cannot create the results database: {blocking} is "
                              f"a file, not a directory")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path, timeout=LOCK_TIMEOUT_S)
        except (sqlite3.DatabaseError, OSError) as exc:
            raise VbenchError(f"{self.path}: cannot open results database ({exc})") from None
        try:
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA foreign_keys=ON")
            self._db.executescript(SCHEMA)
            self._check_version()
        except sqlite3.DatabaseError as exc:
            self._db.close()
            raise VbenchError(f"{self.path}: not a usable vbench results database ({exc})") \
                from None
        except BaseException:
            self._db.close()
            raise

    def _check_version(self) -> None:
        query = "SELECT value FROM meta WHERE key = 'schema'"
        row = self._db.execute(query).fetchone()
        if row is None:  # a new file, which another process may be creating too
            with self._db:
                self._db.execute("INSERT OR IGNORE INTO meta VALUES ('schema', ?)",
                                 (str(SCHEMA_VERSION),))
                self._db.execute("INSERT OR IGNORE INTO meta VALUES ('key_version', ?)",
                                 (str(KEY_VERSION),))
            row = self._db.execute(query).fetchone()
        version = row[0]
        if int(version) != SCHEMA_VERSION:
            raise VbenchError(f"{self.path}: results schema {version}, this vbench reads "
                              f"{SCHEMA_VERSION}")
        keys = self._db.execute("SELECT value FROM meta WHERE key = 'key_version'").fetchone()
        # a database from before key versions has no such row: its jobs are keyed at 1
        self.key_version = 1 if keys is None else int(keys[0])
        if self.key_version not in KEY_VERSIONS:
            raise VbenchError(f"{self.path}: its jobs are keyed at version {self.key_version}, "
                              f"this vbench knows {', '.join(map(str, KEY_VERSIONS))}")

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- writing ---------------------------------------------------------------------

    def finished_keys(self) -> set[str]:
        rows = self._db.execute("SELECT job_key FROM runs WHERE status = 'finished'")
        return {key for (key,) in rows}

    # --- claims ------------------------------------------------------------------------

    def claim(self, job_key: str) -> bool:
        """Claim an unfinished job for this process; False if it is finished, or claimed by
        a process that is alive."""
        host, pid, now = socket.gethostname(), os.getpid(), time.time()
        self._db.execute("BEGIN IMMEDIATE")
        try:
            done = self._db.execute("SELECT 1 FROM runs WHERE job_key = ? AND status = "
                                    "'finished'", (job_key,)).fetchone()
            held = self._db.execute("SELECT host, pid, heartbeat FROM claims WHERE job_key = "
                                    "?", (job_key,)).fetchone()
            free = done is None and (held is None or (held[0], held[1]) == (host, pid)
                                     or _gone(held[0], held[1], held[2], now))
            if free:
                self._db.execute("INSERT INTO claims VALUES (?, ?, ?, ?, ?) ON CONFLICT "
                                 "(job_key) DO UPDATE SET host = excluded.host, pid = "
                                 "excluded.pid, claimed_at = excluded.claimed_at, heartbeat "
                                 "= excluded.heartbeat", (job_key, host, pid, _now(), now))
            self._db.execute("COMMIT")
        except BaseException:  # an error, or Ctrl-C: whatever was begun is undone
            if self._db.in_transaction:
                self._db.rollback()
            raise
        return free

    def renew(self, job_keys: list[str]) -> None:
        """Renew this process's claims on ``job_keys`` (the heartbeat)."""
        with self._db:
            self._db.executemany("UPDATE claims SET heartbeat = ? WHERE job_key = ? AND host "
                                 "= ? AND pid = ?", [(time.time(), key, socket.gethostname(),
                                                      os.getpid()) for key in job_keys])

    def release(self, job_keys: list[str]) -> None:
        """Drop this process's claims on ``job_keys`` (jobs it will not finish)."""
        with self._db:
            self._db.executemany("DELETE FROM claims WHERE job_key = ? AND host = ? AND pid "
                                 "= ?", [(key, socket.gethostname(), os.getpid())
                                         for key in job_keys])

    def claims(self) -> list[tuple[str, str, int, float]]:
        """(job key, host, pid, heartbeat) of every claim."""
        return [(str(key), str(host), int(pid), float(beat)) for key, host, pid, beat in
                self._db.execute("SELECT job_key, host, pid, heartbeat FROM claims ORDER BY "
                                 "job_key")]

    def _upsert(self, job: JobSpec, provenance: JobOrigin, **columns: Any) -> int:
        if job.key_version != self.key_version:
            raise VbenchError(f"{self.path}: its jobs are keyed at version {self.key_version}, "
                              f"not {job.key_version} ({job.title})")
        values = {
            "job_key": job.key, "scenario": job.scenario,
            "scenario_file": provenance.scenario_file, "condition_id": job.condition,
            "controller": job.label, "controller_plugin": job.controller.name,
            "backend": job.backend.name, "seed_index": job.seed.index,
            "root_seed": job.seed.root,
            "config_json": json.dumps(job.canonical(), sort_keys=True),
            "host": socket.gethostname(), "git_revision": provenance.git_revision, **columns}
        names = ", ".join(values)
        marks = ", ".join("?" for _ in values)
        updates = ", ".join(f"{name} = excluded.{name}" for name in values if name != "job_key")
        self._db.execute(f"INSERT INTO runs ({names}) VALUES ({marks}) "
                         f"ON CONFLICT (job_key) DO UPDATE SET {updates}", tuple(values.values()))
        (run_id,) = self._db.execute("SELECT id FROM runs WHERE job_key = ?",
                                     (job.key,)).fetchone()
        return int(run_id)

    def record_finished(self, job: JobSpec, result: JobResult, provenance: JobOrigin) -> int:
        """Store a finished run with its series and files, in one transaction."""
        with self._db:
            run_id = self._upsert(
                job, provenance, status="finished", metrics_json=json.dumps(result.metrics),
                versions_json=json.dumps(result.versions, sort_keys=True),
                timing_json=json.dumps(result.timing), error=None, traceback=None,
                finished_at=_now(), duration_s=result.duration_s)
            self._db.execute("DELETE FROM series WHERE run_id = ?", (run_id,))
            self._db.execute("DELETE FROM artifacts WHERE run_id = ?", (run_id,))
            self._db.execute("DELETE FROM claims WHERE job_key = ?", (job.key,))
            self._db.executemany(
                "INSERT INTO series VALUES (?, ?, ?, ?, ?)",
                [(run_id, name, str(array.dtype), int(array.size),
                  zlib.compress(np.ascontiguousarray(array).tobytes(), 6))
                 for name, array in result.series.items()])
            self._db.executemany("INSERT INTO artifacts VALUES (?, ?, ?)",
                                 [(run_id, name, data) for name, data in
                                  result.artifacts.items()])
        return run_id

    def record_failed(self, job: JobSpec, provenance: JobOrigin, error: str,
                      traceback: str | None) -> None:
        """Store a failed run (a rerun retries it); drops what a previous attempt left."""
        with self._db:
            run_id = self._upsert(job, provenance, status="failed", error=error,
                                  traceback=traceback, metrics_json=None, finished_at=_now(),
                                  duration_s=None)
            self._db.execute("DELETE FROM series WHERE run_id = ?", (run_id,))
            self._db.execute("DELETE FROM artifacts WHERE run_id = ?", (run_id,))
            self._db.execute("DELETE FROM claims WHERE job_key = ?", (job.key,))

    # --- reading ---------------------------------------------------------------------

    def runs(self, scenario: str | None = None, status: str | None = None) -> list[RunRow]:
        query = ("SELECT id, job_key, scenario, condition_id, controller, backend, seed_index, "
                 "status, metrics_json, config_json, versions_json, timing_json, git_revision, "
                 "error, duration_s, finished_at, traceback, host, scenario_file FROM runs")
        clauses, args = [], []
        if scenario is not None:
            clauses.append("scenario = ?")
            args.append(scenario)
        if status is not None:
            clauses.append("status = ?")
            args.append(status)
        if clauses:
            query += " WHERE " + " AND ".join(clauses)
        query += " ORDER BY scenario, condition_id, controller, seed_index, id"
        return [RunRow(row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7],
                       json.loads(row[8] or "{}"), decode_job(json.loads(row[9])),
                       json.loads(row[10] or "{}"), json.loads(row[11] or "{}"), row[12],
                       row[13], row[14], row[15], row[16], row[17], row[18])
                for row in self._db.execute(query, args)]

    def scenarios(self) -> list[str]:
        """The names of the scenarios with stored runs."""
        return [name for (name,) in self._db.execute(
            "SELECT DISTINCT scenario FROM runs ORDER BY scenario")]

    def find(self, reference: str) -> RunRow:
        """The run with this id, job key, or unique job-key prefix (6 characters or more)."""
        runs = self.runs()
        if reference.isdigit():
            found = [run for run in runs if run.id == int(reference)]
        elif len(reference) >= 6:
            found = [run for run in runs if run.job_key.startswith(reference)]
        else:
            raise VbenchError(f"{reference!r}: give a run id or at least 6 characters of a job "
                              f"key (`vbench results --format json` lists them)")
        if len(found) != 1:
            raise VbenchError(f"{self.path}: {'no' if not found else len(found)} run(s) match "
                              f"{reference!r}" + ("; give more of the key" if found else ""))
        return found[0]

    def series_names(self, run_id: int) -> list[str]:
        rows = self._db.execute("SELECT name FROM series WHERE run_id = ? ORDER BY name",
                                (run_id,))
        return [name for (name,) in rows]

    def series(self, run_id: int, name: str) -> np.ndarray:
        row = self._db.execute("SELECT dtype, length, data FROM series WHERE run_id = ? "
                               "AND name = ?", (run_id, name)).fetchone()
        if row is None:
            raise VbenchError(f"run {run_id} has no series '{name}'")
        dtype, length, data = row
        array = np.frombuffer(zlib.decompress(data), dtype=np.dtype(dtype))
        if array.size != length:
            raise VbenchError(f"run {run_id}: series '{name}' is corrupt")
        return array

    def artifact(self, run_id: int, name: str) -> bytes:
        row = self._db.execute("SELECT data FROM artifacts WHERE run_id = ? AND name = ?",
                               (run_id, name)).fetchone()
        if row is None:
            raise VbenchError(f"run {run_id} has no artifact '{name}'")
        return bytes(row[0])

    def artifact_names(self, run_id: int) -> Iterator[str]:
        rows = self._db.execute("SELECT name FROM artifacts WHERE run_id = ? ORDER BY name",
                                (run_id,))
        return (name for (name,) in rows)
