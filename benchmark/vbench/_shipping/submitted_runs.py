"""Submitted records as leaderboard runs, each row marked verified (by whom, when) or not."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from vbench._engine.job_record import decode_job
from vbench._engine.results import RunRow
from vbench._shipping.submission import SubmissionRecord, read_submission
from vbench.errors import VbenchError


@dataclass(frozen=True)
class SubmittedScenario:
    """One record's runs, as the store's rows, and the mark of its rows."""

    file: Path
    record: SubmissionRecord
    runs: list[RunRow]

    @property
    def mark(self) -> str:
        found = self.record.verified_by()
        if not found:
            return f"unverified: submitted by {self.record.submitter}"
        last = found[-1]
        return f"verified by {last.by} on {last.at} (seeds {', '.join(map(str, last.seeds))})"


def _metric(value: float | None) -> float:
    return math.nan if value is None else value


def record_runs(record: SubmissionRecord) -> list[RunRow]:
    """The record's runs in the form of the results store's."""
    versions = {"python": record.provenance.python, "numerics": record.provenance.numerics,
                "cpu": record.provenance.cpu, "vbench": record.vbench.version,
                **record.provenance.libraries,
                **{p.name: f"{p.distribution} {p.version}" for p in record.plugins}}
    return [RunRow(index, entry.job_key, record.scenario.name, entry.condition,
                   entry.controller, stored.backend.name, entry.seed_index,
                   "finished", {k: _metric(v) for k, v in entry.metrics.items()}, stored,
                   versions, {}, record.vbench.git_revision, None, entry.duration_s,
                   entry.finished_at, host=f"submitted by {record.submitter}",
                   scenario_file=record.scenario.file)
            for index, entry in enumerate(record.runs, start=1)
            for stored in [decode_job(entry.config)]]


def read_folder(folder: Path) -> list[SubmittedScenario]:
    """Every record (``*.json``) in ``folder``; a file that is not one stops with its name."""
    if not folder.is_dir():
        raise VbenchError(f"{folder}: no such folder of submitted records")
    out = []
    for path in sorted(folder.glob("*.json")):
        record = read_submission(path)
        out.append(SubmittedScenario(path, record, record_runs(record)))
    return out
