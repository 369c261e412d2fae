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
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from vbench.api import (
    LEARNED_PREFIX,
    RESTORING,
    Backend,
    ComponentError,
    Controller,
    ControllerContext,
    JobOutcome,
    JobReporter,
)
from vbench.metrics import evaluation_metrics, training_metrics
from vbench.observation import Eyes, ScheduledPerturbation
from vbench.plugins import Registry, default_registry
from vbench.protocol import PhaseRecord, make_schedule, run_phase
from vbench.scenario import Job, load_texture_set
from vbench.schema import EvalConfig, TrainConfig

TEST_STREAM = 2**31
STATE_FILE = "controller_state"


@dataclass(frozen=True)
class JobSeeds:
    schedule: np.random.SeedSequence
    controller: np.random.SeedSequence
    test: np.random.SeedSequence


def job_seeds(root: int, index: int) -> JobSeeds:
    schedule, controller = np.random.SeedSequence(root, spawn_key=(index,)).spawn(2)
    return JobSeeds(schedule, controller, np.random.SeedSequence(root, spawn_key=(TEST_STREAM,)))


@dataclass
class JobResult:
    """Metrics, per-iteration series and artifact files of a finished job."""

    metrics: dict[str, float]
    series: dict[str, np.ndarray]
    artifacts: dict[str, bytes] = field(default_factory=dict)
    versions: dict[str, str] = field(default_factory=dict)
    duration_s: float = 0.0
    timing: dict[str, float] = field(default_factory=dict)


def _build(registry: Registry, kind: str, config: dict[str, Any], *args: Any,
           context: dict[str, Any] | None = None) -> Any:
    spec = registry.get(kind, config["name"])
    return spec.factory(spec.validate(config["params"], context), *args)


@dataclass
class Components:
    """A job's backend, its eyes (with the perturbation chain) and its controller."""

    backend: Backend
    eyes: Eyes
    controller: Controller


def build_components(config: dict[str, Any], registry: Registry,
                     controller_seed: np.random.SeedSequence,
                     restoring: bool = False) -> Components:
    """Build what a resolved job config names; the caller closes the backend.

    ``restoring``: the caller loads the controller's stored state next, so the controller
    neither needs nor loads what it would start from (:attr:`ControllerContext.restoring`).
    """
    backend: Backend = _build(registry, "backend", config["backend"])
    try:
        perturbations = [
            ScheduledPerturbation(item["name"], _build(registry, "perturbation", item,
                                                       backend.camera), item["onset"])
            for item in config["perturbations"]]
        controller: Controller = _build(
            registry, "controller", config["controller"],
            ControllerContext(np.random.default_rng(controller_seed), controller_seed,
                              seed_index=config["seed"]["index"], restoring=restoring),
            context={RESTORING: restoring})
    except BaseException:
        backend.close()
        raise
    return Components(backend, Eyes(backend, perturbations, controller.observation_size),
                      controller)


def run_job(job: Job, reporter: JobReporter | None = None,
            registry: Registry | None = None) -> JobResult:
    """Train the job's controller, then test it; raise whatever a component raises."""
    registry = registry or default_registry()
    config = job.config
    seeds = job_seeds(config["seed"]["root"], config["seed"]["index"])
    train_config = TrainConfig.model_validate(config["protocol"]["train"])
    test_config = EvalConfig.model_validate(config["protocol"]["test"])
    started = time.perf_counter()
    parts = build_components(config, registry, seeds.controller)
    backend, eyes, controller = parts.backend, parts.eyes, parts.controller
    try:
        def progress(phase: str) -> Any:
            return None if reporter is None else (lambda d, t: reporter(phase, d, t))

        metrics: dict[str, float] = {}
        series: dict[str, np.ndarray] = {}
        timing: dict[str, float] = {}
        if train_config.enabled:
            train_set = load_texture_set(registry, config["textures"]["train"])
            train_schedule = make_schedule(train_config, len(train_set),
                                           np.random.default_rng(seeds.schedule))
            train_started = time.perf_counter()
            train = run_phase(backend, eyes, controller, train_set, train_schedule,
                              training=True, progress=progress("train"))
            train_seconds = time.perf_counter() - train_started
            metrics.update(_train_metrics(train, train_config))
            timing = {"train_s": train_seconds, "train_iterations_per_s":
                      train_config.iterations / max(train_seconds, 1e-9)}
            series.update(_series("train", train))
        if test_config.enabled:
            test_set = load_texture_set(registry, config["textures"]["test"])
            test_schedule = make_schedule(test_config, len(test_set),
                                          np.random.default_rng(seeds.test))
            test = run_phase(backend, eyes, controller, test_set, test_schedule,
                             training=False, progress=progress("test"))
            metrics.update(evaluation_metrics(test.errors, test_config.stimulus_period))
            metrics["test_median_raw"] = evaluation_metrics(
                test.raw_errors, test_config.stimulus_period)["test_median"]
            series.update(_series("test", test))
        metrics.update(learned_metrics(controller))
        artifacts = _artifacts(controller)
    finally:
        backend.close()
    return JobResult(metrics, series, artifacts, versions(registry),
                     time.perf_counter() - started, timing)


def _train_metrics(record: PhaseRecord, config: TrainConfig) -> dict[str, float]:
    metrics = training_metrics(record.errors, config.stimulus_period, config.ame_window,
                               config.tail_stimuli)
    raw = training_metrics(record.raw_errors, config.stimulus_period, config.ame_window,
                           config.tail_stimuli)
    metrics["ame_final_raw"] = raw["ame_final"]
    return metrics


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
    found = {"python": platform.python_version()}
    for name in RECORDED_DISTRIBUTIONS:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    found.update(registry.plugin_versions())
    return found


def execute(job: Job, reporter: JobReporter | None = None,
            registry: Registry | None = None) -> JobOutcome:
    """Run a job with one BLAS thread; turn any failure into an outcome, never raise."""
    try:
        with threadpool_limits(limits=1):
            result = run_job(job, reporter, registry)
        return JobOutcome(job.key, result=result)
    except (Exception, SystemExit) as exc:  # a crashing plugin fails its job, not the sweep
        return JobOutcome(job.key, error=f"{type(exc).__name__}: {exc}",
                          traceback=traceback.format_exc())
