"""Checking a submission record: re-run a sample of its seeds and compare the bits.

The seeds are drawn by a generator seeded from the record's digest, so neither the
submitter nor the verifier picks them, and the same record always draws the same ones.
Every run of a drawn seed (each condition and controller) is re-run from its stored
configuration, and every metric the record holds is compared as a float64 bit pattern.
"""

from __future__ import annotations

import functools
import math
import struct
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

from vbench._engine import metrics_catalog as catalog
from vbench._engine.job_record import decode_job
from vbench._engine.job_run import execute
from vbench._engine.jobs import JobResult, JobSpec
from vbench._engine.metrics import training_curve
from vbench._engine.scenario_run import ExecutorChoice, make_executor
from vbench._engine.stored_run import CHANGED, job_of
from vbench._host.plugins import Registry
from vbench._reporting.leaderboard import CHECKPOINTS
from vbench._shipping.submission import SubmissionRecord, SubmittedRun, Verification, sha256_bytes
from vbench._shipping.submit import now
from vbench.api import JobOutcome
from vbench.errors import ComponentError, VbenchError
from vbench.numerics import cpu_label, numerics_label


def drawn_seeds(record: SubmissionRecord, count: int) -> list[int]:
    """``count`` of the record's seed indices, drawn from its digest."""
    seeds = record.seed_indices()
    rng = np.random.default_rng(int(record.digest(), 16))
    picked = rng.choice(len(seeds), size=min(count, len(seeds)), replace=False)
    return sorted(seeds[int(index)] for index in picked)


def check_plugins(record: SubmissionRecord, registry: Registry) -> list[str]:
    """Plugins the record needs that are missing here or at another version."""
    problems = []
    installed = registry.plugins
    for plugin in record.plugins:
        info = installed.get(plugin.name)
        if info is None:
            problems.append(f"plugin {plugin.name!r} is not installed (the record needs "
                            f"{plugin.distribution} {plugin.version}: pip install "
                            f"'{plugin.distribution}=={plugin.version}')")
        elif (info.distribution, info.version) != (plugin.distribution, plugin.version):
            problems.append(f"plugin {plugin.name!r} is {info.distribution} {info.version} "
                            f"here; the record was made with {plugin.distribution} "
                            f"{plugin.version}")
    try:
        mine = metadata.version("vbench")
    except metadata.PackageNotFoundError:
        mine = "not installed"
    if mine != record.vbench.version:
        problems.append(f"vbench is {mine} here; the record was made with vbench "
                        f"{record.vbench.version}")
    return problems


def _bits(value: float | None) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "nan"
    return struct.pack("<d", float(value)).hex()


@dataclass(frozen=True)
class MetricDiff:
    """A metric whose re-run value differs from the record's."""

    run: str
    metric: str
    recorded: float | None
    rerun: float | None

    def line(self) -> str:
        return (f"{self.run}: {self.metric}: recorded {self.recorded!r}, re-run "
                f"{self.rerun!r}")


@dataclass
class Outcome:
    """What verifying a record found."""

    seeds: list[int]
    runs: int
    diffs: list[MetricDiff] = field(default_factory=list)
    failures: list[str] = field(default_factory=list)

    @property
    def verified(self) -> bool:
        return not self.diffs and not self.failures


def _job(entry: SubmittedRun, registry: Registry) -> JobSpec:
    try:  # the record's configs were decoded when it was read
        job = job_of(decode_job(entry.config), registry)
    except ComponentError as exc:
        raise VbenchError(f"run {entry.job_key}: {exc}") from None
    if job.key != entry.job_key:
        raise VbenchError(f"run {entry.job_key}: {CHANGED}")
    return job


def _check_start_files(entry: SubmittedRun) -> list[str]:
    problems = []
    for item in entry.start_files:
        path = Path(item.name)
        if not path.is_file():
            raise VbenchError(f"run {entry.job_key}: its start file {item.name} is not here; "
                              f"put the submitter's file at that path")
        if sha256_bytes(path.read_bytes()) != item.sha256:
            problems.append(f"run {entry.job_key}: start file {item.name}: its SHA-256 "
                            f"differs from the record's")
    return problems


def _rerun_metrics(job: JobSpec, result: JobResult) -> dict[str, float]:
    metrics = dict(result.metrics)
    train = job.protocol.train
    if train.enabled and "train/error" in result.series:
        curve = training_curve(result.series["train/error"], train.stimulus_period,
                               train.ame_window)
        for iteration in CHECKPOINTS:
            if iteration < train.iterations:
                metrics[catalog.checkpoint(iteration).name] = float(
                    curve[iteration // train.stimulus_period - 1])
    return metrics


def _compare(entry: SubmittedRun, metrics: dict[str, float]) -> list[MetricDiff]:
    name = f"{entry.condition} / {entry.controller} / seed {entry.seed_index}"
    diffs = []
    for metric in sorted(set(entry.metrics) | set(metrics)):
        recorded, rerun = entry.metrics.get(metric), metrics.get(metric)
        if metric not in entry.metrics or metric not in metrics or \
                _bits(recorded) != _bits(rerun):
            diffs.append(MetricDiff(name, metric, recorded, rerun))
    return diffs


def trusting_runs(record: SubmissionRecord) -> list[str]:
    """The runs whose controller would run code from a file (``trust_code = true``)."""
    return [f"{run.condition} / {run.controller} / seed {run.seed_index}"
            for run in record.runs
            if decode_job(run.config).controller.params.get("trust_code") is True]


def verify(record: SubmissionRecord, registry: Registry, seeds: int,
           workers: int, trust_code: bool = False) -> Outcome:
    """Re-run the drawn seeds' runs and compare every metric bit for bit."""
    trusting = trusting_runs(record)
    if trusting and not trust_code:
        raise VbenchError(f"the record's runs {', '.join(trusting[:3])} load a model with "
                          f"trust_code = true (unpickling runs the file's code); pass "
                          f"--trust-code only if you trust the submitter's files")
    problems = check_plugins(record, registry)
    if problems:
        raise VbenchError("cannot verify here: " + "; ".join(problems))
    chosen = drawn_seeds(record, seeds)
    entries = [entry for entry in record.runs if entry.seed_index in chosen]
    outcome = Outcome(chosen, len(entries))
    if sha256_bytes(record.scenario.document.encode("utf-8")) != record.scenario.sha256:
        outcome.failures.append("scenario.document: its SHA-256 is not scenario.sha256 (the "
                                "document was changed)")
    jobs = {}
    for entry in entries:
        job = _job(entry, registry)
        outcome.failures += _check_start_files(entry)
        jobs[job.key] = (job, entry)
    runner = make_executor(registry, ExecutorChoice("serial" if workers == 1 else "process",
                                                    None, workers))
    run_job = functools.partial(execute, registry=registry) if runner.in_process else execute

    def on_outcome(result: JobOutcome) -> None:
        job, entry = jobs[result.key]
        if result.error is not None or not isinstance(result.result, JobResult):
            outcome.failures.append(f"{job.title}: the re-run failed: {result.error}")
            return
        outcome.diffs += _compare(entry, _rerun_metrics(job, result.result))

    runner.run([job for job, _ in jobs.values()], run_job, on_outcome,
               lambda key, phase, done, total: None)
    return outcome


def stamp(record: SubmissionRecord, outcome: Outcome, by: str) -> SubmissionRecord:
    """The record with a verification of ``outcome`` added."""
    mine = metadata.version("vbench")
    entry = Verification(by=by, at=now(), record_sha256=record.digest(), seeds=outcome.seeds,
                         runs=outcome.runs, vbench=mine, cpu=cpu_label(),
                         numerics=numerics_label())
    return record.model_copy(update={"verifications": [*record.verifications, entry]})
