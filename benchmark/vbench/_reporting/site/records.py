"""What a published scenario keeps: its rows over seeds, every run's scores, provenance.

``vbench leaderboard`` writes one JSON record per scenario into ``<folder>/data/``; the
site is rendered from those records alone, so a scenario republished from its own
database leaves the others' records (and their pages) as they were.
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from vbench._engine.job_record import StoredPerturbation, TextureReference
from vbench._engine.metrics import LEARNED_PREFIX, Estimate
from vbench._engine.results import RunRow
from vbench._reporting.grouping import group_runs
from vbench._reporting.leaderboard import Row, table_columns

DATA_FOLDER = "data"
#: Bumped when a record's layout changes incompatibly.
RECORD_VERSION = 1


@dataclass(frozen=True)
class RunScores:
    """One run's scalar metrics (the controller's summaries left out)."""

    seed: int
    metrics: dict[str, float]


@dataclass(frozen=True)
class RowRecord:
    """A condition and controller over its seeds."""

    condition: str
    controller: str
    plugin: str
    backend: str
    insult: str
    train_textures: str
    test_textures: str
    trained: bool
    cells: dict[str, Estimate]
    runs: tuple[RunScores, ...]
    mark: str = ""  # a submitted record's: "verified by ... on ..." or "unverified ..."

    def value(self, column: str) -> Estimate | None:
        cell = self.cells.get(column)
        return cell if cell is not None and cell.count else None


@dataclass(frozen=True)
class ProvenanceGroup:
    """Runs that share a code revision, versions and machine."""

    revision: str
    dirty: bool
    versions: str
    host: str
    first: str
    last: str
    runs: int


@dataclass(frozen=True)
class ScenarioRecord:
    """A published scenario."""

    scenario: str
    description: str
    columns: tuple[str, ...]
    rows: tuple[RowRecord, ...]
    provenance: tuple[ProvenanceGroup, ...] = field(default=())

    def path(self, folder: Path) -> Path:
        return folder / DATA_FOLDER / f"{self.scenario}.json"


def _iterations(count: int) -> str:
    return f"{count // 1000}k" if count >= 1000 and count % 1000 == 0 else str(count)


def insult_label(perturbations: Sequence[StoredPerturbation]) -> str:
    """A short name of a run's insults: ``clean``, ``tilt 2``, ``blur 4 + roll 5``; one
    that strikes or ends mid-training, or ramps, says so (``tilt 2 from 100k to 200k``)."""
    if not perturbations:
        return "clean"
    parts = []
    for entry in perturbations:
        numbers = {key: value for key, value in entry.params.items()
                   if isinstance(value, int | float) and not isinstance(value, bool)}
        if len(numbers) == 1:
            part = f"{entry.name} {next(iter(numbers.values())):g}"
        else:
            part = entry.name + "".join(f" {key}={value:g}"
                                        for key, value in sorted(numbers.items()))
        schedule = entry.schedule
        if schedule.ramp is not None:
            part += " ramped"
        if schedule.onset:
            part += f" from {_iterations(schedule.onset)}"
        if schedule.offset is not None:
            part += f" to {_iterations(schedule.offset)}"
        parts.append(part)
    return " + ".join(parts)


def _texture_reference(entry: TextureReference) -> str:
    return entry if isinstance(entry, str) else entry.name


def _description(runs: Iterable[RunRow]) -> str:
    """The scenario file's description, if the file is still where it ran from."""
    for run in runs:
        if run.scenario_file and Path(run.scenario_file).is_file():
            try:
                header = tomllib.loads(Path(run.scenario_file).read_text("utf-8"))
            except (OSError, tomllib.TOMLDecodeError):
                continue
            return str(header.get("scenario", {}).get("description", ""))
    return ""


#: What the provenance table shows of each run's versions: the kernels, the CPU, and what
#: rendered the images (software GL must be visible).
PROVENANCE_KEYS = ("python", "numpy", "vbench", "numerics", "cpu", "gl_renderer", "renderer")


def _provenance(runs: Iterable[RunRow]) -> tuple[ProvenanceGroup, ...]:
    groups: dict[tuple[str, str, str], list[str]] = {}
    for run in runs:
        versions = ", ".join(f"{name} {version}" for name, version in sorted(run.versions.items())
                             if name in PROVENANCE_KEYS)
        key = (run.git_revision or "unknown", versions, run.host or "unknown")
        groups.setdefault(key, []).append(run.finished_at or "")
    out = []
    for (revision, versions, host), dates in sorted(groups.items()):
        dirty = revision.endswith("-dirty")
        out.append(ProvenanceGroup(revision.removesuffix("-dirty"), dirty, versions, host,
                              min(dates), max(dates), len(dates)))
    return tuple(out)


def scenario_record(name: str, rows: Sequence[Row], runs: Sequence[RunRow],
                    marks: dict[tuple[str, str], str] | None = None) -> ScenarioRecord:
    """The record of a scenario from its leaderboard rows and its finished runs; ``marks``
    labels the rows of submitted records by (condition, controller)."""
    members = {(condition, controller): group
               for _, condition, controller, group in group_runs(runs)}
    records = []
    for row in rows:
        group = members[(row.condition, row.controller)]
        first = group[0]
        config = first.config
        records.append(RowRecord(
            condition=row.condition, controller=row.controller,
            plugin=config.controller.name, backend=row.backend,
            insult=insult_label(config.perturbations),
            train_textures=_texture_reference(config.textures.train),
            test_textures=_texture_reference(config.textures.test),
            trained=first.trained,
            cells={**row.cells, **{f"{LEARNED_PREFIX}{k}": v for k, v in row.learned.items()}},
            runs=tuple(RunScores(run.seed_index, {
                key: float(value) for key, value in sorted(run.metrics.items())
                if not key.startswith(LEARNED_PREFIX) and isinstance(value, int | float)})
                for run in sorted(group, key=lambda r: r.seed_index)),
            mark=(marks or {}).get((row.condition, row.controller), "")))
    return ScenarioRecord(name, _description(runs), tuple(table_columns(rows)),
                          tuple(records), _provenance(runs))


# --- JSON ----------------------------------------------------------------------------------

def _number(value: float) -> float | None:
    return None if math.isnan(value) else value


def _estimate_json(cell: Estimate) -> list[float | int | None]:
    return [_number(cell.mean), _number(cell.low), _number(cell.high), cell.count]


def _estimate(value: list[Any]) -> Estimate:
    mean, low, high, count = value
    nan = float("nan")
    return Estimate(nan if mean is None else mean, nan if low is None else low,
                    nan if high is None else high, int(count))


def write_record(folder: Path, record: ScenarioRecord) -> Path:
    """Write a record as ``data/<scenario>.json`` (NaN as null, keys sorted: diffable)."""
    body = asdict(record)
    body["version"] = RECORD_VERSION
    for row, source in zip(body["rows"], record.rows, strict=True):
        row["cells"] = {name: _estimate_json(cell) for name, cell in source.cells.items()}
        for run in row["runs"]:
            run["metrics"] = {key: _number(value) for key, value in run["metrics"].items()}
    path = record.path(folder)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(body, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return path


def read_record(path: Path) -> ScenarioRecord:
    """A record written by :func:`write_record`."""
    body = json.loads(path.read_text(encoding="utf-8"))
    if body.get("version") != RECORD_VERSION:
        raise ValueError(f"{path}: a leaderboard record of version {body.get('version')}, "
                         f"not {RECORD_VERSION}: publish it again with `vbench leaderboard`")
    nan = float("nan")
    rows = tuple(RowRecord(
        condition=row["condition"], controller=row["controller"], plugin=row["plugin"],
        backend=row["backend"], insult=row["insult"], train_textures=row["train_textures"],
        test_textures=row["test_textures"], trained=row["trained"],
        cells={name: _estimate(cell) for name, cell in row["cells"].items()},
        runs=tuple(RunScores(run["seed"], {key: nan if value is None else value
                                           for key, value in run["metrics"].items()})
                   for run in row["runs"]), mark=row.get("mark", ""))
        for row in body["rows"])
    return ScenarioRecord(body["scenario"], body["description"], tuple(body["columns"]), rows,
                          tuple(ProvenanceGroup(**entry) for entry in body["provenance"]))


def read_records(folder: Path) -> list[ScenarioRecord]:
    """Every record in ``<folder>/data``, by scenario name."""
    return [read_record(path) for path in sorted((folder / DATA_FOLDER).glob("*.json"))]
