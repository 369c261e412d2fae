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
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import TypeVar

import numpy as np
from threadpoolctl import threadpool_limits

from vbench import metrics_catalog as catalog
from vbench import startfiles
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
from vbench.jobs import JobResult, JobSpec
from vbench.metrics import LEARNED_PREFIX, evaluation_metrics, training_metrics
from vbench.numerics import cpu_label, numerics_label
from vbench.observation import Eyes, ScheduledPerturbation
from vbench.plugins import ComponentSpec, Registry, default_registry
from vbench.protocol import PhaseRecord, ProgressCallback, make_schedule, run_phase
from vbench.recovery import recovery_metrics, schedule_events
from vbench.schedules import ramped
from vbench.schema import TrainConfig
from vbench.textures import load_texture_set, texture_resolver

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
    component would start from is dropped (:mod:`vbench.startfiles`).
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


def run_job(job: JobSpec, reporter: JobReporter | None = None,
            registry: Registry | None = None) -> JobResult:
    """Train the job's controller, then test it; raise whatever a component raises."""
    registry = registry or default_registry()
    seeds = job_seeds(job.seed.root, job.seed.index)
    train_config, test_config = job.protocol.train, job.protocol.test
    started = time.perf_counter()
    parts = build_components(job, registry)
    backend, eyes, controller = parts.backend, parts.eyes, parts.controller
    try:
        def progress(phase: str) -> ProgressCallback | None:
            return None if reporter is None else (lambda d, t: reporter(phase, d, t))

        metrics: dict[str, float] = {}
        series: dict[str, np.ndarray] = {}
        timing: dict[str, float] = {}
        if train_config.enabled:
            train_set = load_texture_set(registry, job.textures.train)
            train_schedule = make_schedule(train_config, len(train_set),
                                           np.random.default_rng(seeds.schedule))
            train_started = time.perf_counter()
            train = run_phase(backend, eyes, controller, train_set, train_schedule,
                              training=True, progress=progress("train"))
            train_seconds = time.perf_counter() - train_started
            metrics.update(_train_metrics(train, train_config))
            metrics.update(_recovery_metrics(job, train))
            metrics.update(_action_metrics("train", train))
            timing = {"train_s": train_seconds, "train_iterations_per_s":
                      train_config.iterations / max(train_seconds, 1e-9)}
            series.update(_series("train", train))
        if test_config.enabled:
            test_set = load_texture_set(registry, job.textures.test)
            test_schedule = make_schedule(test_config, len(test_set),
                                          np.random.default_rng(seeds.test))
            test = run_phase(backend, eyes, controller, test_set, test_schedule,
                             training=False, progress=progress("test"))
            metrics.update(evaluation_metrics(test.errors, test_config.stimulus_period))
            metrics[catalog.TEST_MEDIAN_RAW.name] = evaluation_metrics(
                test.raw_errors, test_config.stimulus_period)[catalog.TEST_MEDIAN.name]
            metrics.update(_action_metrics("test", test))
            series.update(_series("test", test))
        metrics.update(learned_metrics(controller))
        artifacts = _artifacts(controller)
        recorded = {**versions(registry), **_renderer(backend)}
    finally:
        backend.close()
    return JobResult(metrics, series, artifacts, recorded, time.perf_counter() - started, timing)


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
