"""Running one job: build its components from the resolved config, train, test, score.

All randomness comes from the scenario's root seed: job ``i`` draws its training
stimuli and its controller's generator from ``SeedSequence(root, spawn_key=(i,))``,
and every job of the scenario shares the test sequence of
``SeedSequence(root, spawn_key=(TEST_STREAM,))``, so conditions are compared on the
same stimuli.
"""

from __future__ import annotations

import platform
import tempfile
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Literal, TypeVar

import numpy as np
from threadpoolctl import threadpool_limits

from vbench._engine import metrics_catalog as catalog
from vbench._engine import startfiles
from vbench._engine.jobs import JobResult, JobSpec, TextureSetChoice
from vbench._engine.metrics import LEARNED_PREFIX, evaluation_metrics, training_metrics
from vbench._engine.observation import Eyes, ScheduledPerturbation
from vbench._engine.protocol import PhaseRecord, ProgressCallback, make_schedule, run_phase
from vbench._engine.recovery_metrics import recovery_metrics, schedule_events
from vbench._engine.schedules import ramped
from vbench._engine.schema import EvalConfig, TrainConfig
from vbench._host.plugins import ComponentSpec, Registry, default_registry
from vbench._host.textures import load_texture_set, texture_resolver
from vbench.api import (
    Backend,
    BackendContext,
    ComponentError,
    Controller,
    ControllerContext,
    JobOutcome,
    JobReporter,
    Params,
    Perturbation,
    PerturbationContext,
)
from vbench.numerics import cpu_label, numerics_label

TEST_STREAM = 2**31
#: Seed streams of a job's components beside the schedule's (0) and the controller's (1).
BACKEND_STREAM, PERTURBATION_STREAM = 2, 3
STATE_FILE = "controller_state"

T = TypeVar("T")


@dataclass(frozen=True)
class JobSeeds:
    """The independent seed streams of a job."""

    schedule: np.random.SeedSequence
    controller: np.random.SeedSequence
    backend: np.random.SeedSequence
    perturbations: np.random.SeedSequence
    test: np.random.SeedSequence


def job_seeds(root: int, index: int) -> JobSeeds:
    schedule, controller = np.random.SeedSequence(root, spawn_key=(index,)).spawn(2)
    return JobSeeds(schedule, controller,
                    np.random.SeedSequence(root, spawn_key=(index, BACKEND_STREAM)),
                    np.random.SeedSequence(root, spawn_key=(index, PERTURBATION_STREAM)),
                    np.random.SeedSequence(root, spawn_key=(TEST_STREAM,)))


@dataclass
class Components:
    """A job's backend, its eyes (with the perturbation chain) and its controller."""

    backend: Backend
    eyes: Eyes
    controller: Controller


def build_components(job: JobSpec, registry: Registry, restoring: bool = False) -> Components:
    """Build what a job names; the caller closes the backend.

    ``restoring``: the caller loads the controller's stored state next, so every file a
    component would start from is dropped (:mod:`vbench._engine.startfiles`).
    """
    seeds = job_seeds(job.seed.root, job.seed.index)
    index = job.seed.index

    backend_spec = registry.get("backend", job.backend.name)
    backend: Backend = _checked(backend_spec.build(
        _prepared(job.backend.params, index, restoring),
        BackendContext(np.random.default_rng(seeds.backend), seeds.backend, index,
                       texture_resolver(registry))), Backend,
        f"backend '{job.backend.name}'")
    try:
        streams = seeds.perturbations.spawn(len(job.perturbations))
        perturbations = []
        for item, stream in zip(job.perturbations, streams, strict=True):
            spec = registry.get("perturbation", item.name)
            params = _prepared(item.params, index, restoring)
            build = _perturbation_builder(spec, backend, stream, index)
            ramp = item.schedule.ramp
            rebuild = None if ramp is None else (
                lambda value, build=build, params=params, ramp=ramp:
                build(ramped(params, ramp, value)))
            perturbations.append(ScheduledPerturbation(item.name, build(params), item.schedule,
                                                       rebuild))
        controller_spec = registry.get("controller", job.controller.name)
        controller: Controller = _checked(controller_spec.build(
            _prepared(job.controller.params, index, restoring),
            ControllerContext(np.random.default_rng(seeds.controller), seeds.controller,
                              index)), Controller, f"controller '{job.controller.name}'")
    except BaseException:
        backend.close()
        raise
    return Components(backend, Eyes(backend, perturbations, controller.observation_size),
                      controller)


def _perturbation_builder(spec: ComponentSpec, backend: Backend,
                          stream: np.random.SeedSequence, index: int
                          ) -> Callable[[Params], Perturbation]:
    """Builds the perturbation from parameters, each time from its own seed stream afresh
    (so a ramp's rebuilds are as deterministic as the first build)."""
    def build(params: Params) -> Perturbation:
        built: Perturbation = spec.build(params, PerturbationContext(
            backend.camera, np.random.default_rng(stream), stream, index))
        return built
    return build


def _prepared(params: Params, seed_index: int, restoring: bool) -> Params:
    return startfiles.without_start(params) if restoring else startfiles.for_seed(
        params, seed_index)


def _checked(component: T, kind: type[T], what: str) -> T:
    if not isinstance(component, kind):
        raise ComponentError(f"the factory of {what} returned {type(component).__name__}, "
                             f"not a {kind.__name__}")
    return component


PhaseName = Literal["train", "test"]


@dataclass(frozen=True)
class PhaseRun:
    """One phase of a job as run: its name, config, textures and stimulus seed."""

    name: PhaseName
    config: TrainConfig | EvalConfig
    textures: TextureSetChoice
    seed: np.random.SeedSequence

    @property
    def training(self) -> bool:
        return self.name == "train"


def job_phases(job: JobSpec, seeds: JobSeeds) -> list[PhaseRun]:
    """The phases a job runs, in order: training (if enabled), then the test (if enabled)."""
    phases = [PhaseRun("train", job.protocol.train, job.textures.train, seeds.schedule),
              PhaseRun("test", job.protocol.test, job.textures.test, seeds.test)]
    return [phase for phase in phases if phase.config.enabled]


@dataclass
class JobRecords:
    """What a job's phases give: metrics and series, and the training's timing."""

    metrics: dict[str, float] = field(default_factory=dict)
    series: dict[str, np.ndarray] = field(default_factory=dict)
    timing: dict[str, float] = field(default_factory=dict)


def run_job(job: JobSpec, reporter: JobReporter | None = None,
            registry: Registry | None = None) -> JobResult:
    """Train the job's controller, then test it; raise whatever a component raises."""
    registry = registry or default_registry()
    seeds = job_seeds(job.seed.root, job.seed.index)
    started = time.perf_counter()
    parts = build_components(job, registry)
    try:
        records = JobRecords()
        for phase in job_phases(job, seeds):
            _run_job_phase(job, phase, parts, registry, reporter, records)
        records.metrics.update(learned_metrics(parts.controller))
        artifacts = _artifacts(parts.controller)
        recorded = {**versions(registry), **_renderer(parts.backend)}
    finally:
        parts.backend.close()
    return JobResult(records.metrics, records.series, artifacts, recorded,
                     time.perf_counter() - started, records.timing)


def _run_job_phase(job: JobSpec, phase: PhaseRun, parts: Components, registry: Registry,
                   reporter: JobReporter | None, records: JobRecords) -> None:
    """Run one phase of the job on its components, adding to ``records``."""
    textures = load_texture_set(registry, phase.textures)
    schedule = make_schedule(phase.config, len(textures), np.random.default_rng(phase.seed))
    progress: ProgressCallback | None = None if reporter is None else (
        lambda done, total: reporter(phase.name, done, total))
    phase_started = time.perf_counter()
    record = run_phase(parts.backend, parts.eyes, parts.controller, textures, schedule,
                       training=phase.training, progress=progress)
    seconds = time.perf_counter() - phase_started
    records.metrics.update(_phase_metrics(job, phase, record))
    records.series.update(_series(phase.name, record))
    if phase.training:
        records.timing.update({"train_s": seconds, "train_iterations_per_s":
                               phase.config.iterations / max(seconds, 1e-9)})


def _phase_metrics(job: JobSpec, phase: PhaseRun, record: PhaseRecord) -> dict[str, float]:
    """The scores of a phase: training's AME and recovery, or the test's error; and how
    often either's commands were clipped."""
    if phase.training:
        metrics = {**_train_metrics(record, job.protocol.train),
                   **_recovery_metrics(job, record)}
    else:
        metrics = _test_metrics(record, job.protocol.test)
    return {**metrics, **_action_metrics(phase.name, record)}


def _renderer(backend: Backend) -> dict[str, str]:
    """The backend's provenance (its GL renderer, say), checked to be strings."""
    recorded = dict(backend.provenance())
    if not all(isinstance(k, str) and isinstance(v, str) for k, v in recorded.items()):
        raise ComponentError(f"{type(backend).__name__}.provenance() must map strings to "
                             f"strings, not {recorded!r}")
    return recorded


def _train_metrics(record: PhaseRecord, config: TrainConfig) -> dict[str, float]:
    metrics = training_metrics(record.errors, config.stimulus_period, config.ame_window,
                               config.tail_stimuli)
    raw = training_metrics(record.raw_errors, config.stimulus_period, config.ame_window,
                           config.tail_stimuli)
    metrics[catalog.AME_FINAL_RAW.name] = raw[catalog.AME_FINAL.name]
    return metrics


def _test_metrics(record: PhaseRecord, config: EvalConfig) -> dict[str, float]:
    metrics = evaluation_metrics(record.errors, config.stimulus_period)
    metrics[catalog.TEST_MEDIAN_RAW.name] = evaluation_metrics(
        record.raw_errors, config.stimulus_period)[catalog.TEST_MEDIAN.name]
    return metrics


def _recovery_metrics(job: JobSpec, record: PhaseRecord) -> dict[str, float]:
    """How the controller recovered from insults that strike or go mid-training."""
    config = job.protocol.train
    events = schedule_events(item.schedule for item in job.perturbations)
    if not events.any:
        return {}
    return recovery_metrics(record.errors, config.stimulus_period, config.ame_window, events)


def _action_metrics(phase: str, record: PhaseRecord) -> dict[str, float]:
    """How often the controller's commands were clipped, and how absurd the worst was."""
    out = {catalog.clipped_actions(phase).name: float(record.clipped)}
    if record.beyond_range:
        out[catalog.actions_beyond_range(phase).name] = float(record.beyond_range)
        out[f"{phase}_largest_change_deg"] = record.largest_change_deg
    return out


def _series(phase: str, record: PhaseRecord) -> dict[str, np.ndarray]:
    series = {f"{phase}/error": record.errors, f"{phase}/error_raw": record.raw_errors}
    series.update({f"{phase}/{name}": values for name, values in record.diagnostics.items()})
    return series


def learned_metrics(controller: Controller) -> dict[str, float]:
    """The controller's summary as run metrics (``learned/<name>``), checked to be numbers."""
    out = {}
    for name, value in controller.summary().items():
        try:
            out[f"{LEARNED_PREFIX}{name}"] = float(value)
        except (TypeError, ValueError):
            raise ComponentError(f"{type(controller).__name__}.summary(): {name!r} is not a "
                                 f"number ({value!r})") from None
    return out


def _artifacts(controller: Controller) -> dict[str, bytes]:
    with tempfile.TemporaryDirectory(prefix="vbench-") as folder:
        directory = Path(folder)
        controller.save_state(directory / STATE_FILE)
        controller.artifacts(directory)
        return {path.name: path.read_bytes() for path in sorted(directory.iterdir())
                if path.is_file()}


#: Distributions whose versions a run records besides the plugins' (the textures' source
#: among them).
RECORDED_DISTRIBUTIONS = ("numpy", "numba", "pydantic", "pillow", "mvtb-data")


def versions(registry: Registry) -> dict[str, str]:
    """Python, key libraries and every loaded plugin, with their versions."""
    found = {"python": platform.python_version(), "numerics": numerics_label(),
             "cpu": cpu_label()}
    for name in RECORDED_DISTRIBUTIONS:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    found.update(registry.plugin_versions())
    return found


def execute(job: JobSpec, reporter: JobReporter | None = None,
            registry: Registry | None = None) -> JobOutcome[JobResult]:
    """Run a job with one BLAS thread; turn any failure into an outcome, never raise."""
    try:
        with threadpool_limits(limits=1):
            result = run_job(job, reporter, registry)
        return JobOutcome(job.key, result=result)
    except (Exception, SystemExit) as exc:  # a crashing plugin fails its job, not the sweep
        return JobOutcome(job.key, error=f"{type(exc).__name__}: {exc}",
                          traceback=traceback.format_exc())
