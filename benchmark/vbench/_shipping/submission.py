"""A submission record: one scenario's finished runs, in a file anyone can check.

``vbench submit`` writes it from a results database; ``vbench verify`` re-runs a sample of
its seeds and compares every metric bit for bit; ``vbench leaderboard --records`` shows
it, marked verified or not. The layout is versioned (:data:`RECORD_VERSION`) and has a
JSON Schema (``submission.schema.json`` beside this module, :func:`json_schema`).

The record's digest is the SHA-256 of its canonical JSON without ``verifications``: a
verification names the digest it checked, so a record edited later reads as unverified.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from vbench._engine.folder_names import FolderName
from vbench._engine.job_record import decode_job
from vbench._engine.jobs import canonical_json
from vbench.errors import VbenchError

FORMAT: Literal["vbench-submission"] = "vbench-submission"
RECORD_VERSION: Literal[1] = 1
SCHEMA_FILE = Path(__file__).resolve().parent / "submission.schema.json"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ScenarioDocument(_Strict):
    """The scenario file the runs were made from, as text, and its SHA-256."""

    name: FolderName = Field(description="the scenario's name")
    file: str = Field(description="where the file was when submitted")
    document: str = Field(description="the scenario file's text (TOML)")
    sha256: str = Field(pattern=r"^[0-9a-f]{64}$", description="SHA-256 of the document")


class Software(_Strict):
    """vbench itself."""

    version: str
    git_revision: str | None = Field(description="the checkout's revision (-dirty: changed)")


class PluginVersion(_Strict):
    """A plugin the runs used, and the distribution that provides it."""

    name: str
    distribution: str
    version: str


class MachineProvenance(_Strict):
    """Where the runs ran."""

    cpu: str = Field(description="the CPU model (and whether it has AVX-512)")
    numerics: str = Field(description="the numeric kernels' pin (vbench.numerics)")
    python: str
    libraries: dict[str, str] = Field(description="numpy, numba and the others runs record")
    gl_renderer: str | None = Field(None, description="what rendered the images, as the "
                                                      "backend recorded it (mujoco: the GL "
                                                      "vendor, renderer and version)")
    host: str | None = None


class FileHash(_Strict):
    """A file a run starts from or stores, by name or path, and its SHA-256."""

    name: str
    sha256: str = Field(pattern=r"^[0-9a-f]{64}$")


class SubmittedRun(_Strict):
    """One seed of one condition and controller: its job and its metrics."""

    job_key: str = Field(pattern=r"^[0-9a-f]{20}$")
    condition: str = Field(pattern=r"^[^/\\.][^/\\]*$",
                           description="the condition's id (a folder: no / or leading .)")
    controller: FolderName
    seed_index: int = Field(ge=0)
    config: dict[str, Any] = Field(description="the job's canonical configuration")
    metrics: dict[str, float | None] = Field(description="every stored metric (null: NaN)")
    artifacts: list[FileHash] = Field(description="files the run stored (in the database)")
    start_files: list[FileHash] = Field(description="files the run started from")
    finished_at: str | None = None
    duration_s: float | None = None


class Verification(_Strict):
    """A re-run of some seeds that matched bit for bit."""

    by: str
    at: str
    record_sha256: str = Field(pattern=r"^[0-9a-f]{64}$")
    seeds: list[int]
    runs: int
    vbench: str
    cpu: str
    numerics: str


class SubmissionRecord(_Strict):
    """A scenario's finished runs, with what it takes to check them."""

    format: Literal["vbench-submission"] = FORMAT
    version: Literal[1] = RECORD_VERSION
    created_at: str
    submitter: str = Field(description="who submitted (free text)")
    scenario: ScenarioDocument
    vbench: Software
    plugins: list[PluginVersion]
    provenance: MachineProvenance
    runs: list[SubmittedRun] = Field(min_length=1)
    verifications: list[Verification] = Field(default_factory=list)

    @model_validator(mode="after")
    def _consistent(self) -> SubmissionRecord:
        for index, run in enumerate(self.runs):
            try:
                stored = decode_job(run.config)
            except (KeyError, TypeError, ValueError) as exc:
                raise ValueError(f"runs.{index}.config is not a job's stored form "
                                 f"({type(exc).__name__}: {exc})") from None
            if stored.scenario != self.scenario.name:
                raise ValueError(f"runs.{index}.config.scenario is not scenario.name "
                                 f"({self.scenario.name!r})")
        return self

    def digest(self) -> str:
        """SHA-256 of the canonical JSON of everything but the verifications."""
        body = self.model_dump(mode="json", exclude={"verifications"})
        return hashlib.sha256(canonical_json(body).encode()).hexdigest()

    def seed_indices(self) -> list[int]:
        return sorted({run.seed_index for run in self.runs})

    def verified_by(self) -> list[Verification]:
        """The verifications of this very record (not of an earlier form of it)."""
        digest = self.digest()
        return [item for item in self.verifications if item.record_sha256 == digest]


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def json_schema() -> dict[str, Any]:
    """The JSON Schema of a record."""
    schema = SubmissionRecord.model_json_schema()
    schema["$id"] = "https://vbench.invalid/submission.schema.json"
    schema["title"] = f"vbench submission record, version {RECORD_VERSION}"
    return schema


def read_submission(path: str | Path) -> SubmissionRecord:
    """A record from a file; anything else is a :class:`VbenchError` naming the file."""
    source = Path(path)
    try:
        text = source.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise VbenchError(f"{source}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise VbenchError(f"{source}: cannot read it ({exc})") from None
    try:
        body = json.loads(text)
    except json.JSONDecodeError as exc:
        raise VbenchError(f"{source}: not a vbench submission record: not JSON ({exc}; "
                          f"truncated?)") from None
    if not isinstance(body, dict) or body.get("format") != FORMAT:
        raise VbenchError(f"{source}: not a vbench submission record (no \"format\": "
                          f"\"{FORMAT}\")")
    if body.get("version") != RECORD_VERSION:
        raise VbenchError(f"{source}: a submission record of version {body.get('version')!r}; "
                          f"this vbench reads version {RECORD_VERSION}")
    try:
        return SubmissionRecord.model_validate(body)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(part) for part in first["loc"])
        raise VbenchError(f"{source}: not a valid vbench submission record: {where}: "
                          f"{first['msg']} ({exc.error_count()} problem(s))") from None


def write_submission(record: SubmissionRecord, path: str | Path) -> Path:
    """Write a record (keys sorted, indented: diffable)."""
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(record.model_dump(mode="json"), indent=1, sort_keys=True)
                          + "\n", encoding="utf-8")
    except OSError as exc:
        raise VbenchError(f"{target}: cannot write the record ({exc})") from None
    return target
