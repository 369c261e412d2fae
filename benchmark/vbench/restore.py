"""A finished run rebuilt from the store: its job, typed again, and its components with the
learned state loaded (to probe it, or to test it again)."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vbench.errors import ComponentError
from vbench.execution import STATE_FILE, Components, build_components
from vbench.jobs import (
    Configured,
    ControllerChoice,
    JobSpec,
    PerturbationChoice,
    SeedChoice,
    TextureChoices,
)
from vbench.plugins import Kind, Registry
from vbench.results import ResultStore, RunRow
from vbench.textures import texture_choice


def stored_job(run: RunRow, registry: Registry) -> JobSpec:
    """The job of a stored run, every component's parameters validated again."""
    config = run.config

    def configured(kind: Kind, entry: dict[str, Any], location: str) -> Configured:
        spec = registry.get(kind, entry["name"])
        return Configured(entry["name"], spec.parse(entry["params"], location))

    backend = configured("backend", config["backend"], "backend")
    perturbations = tuple(
        PerturbationChoice.stored(found.name, found.params, entry)
        for index, entry in enumerate(config["perturbations"])
        for found in [configured("perturbation", entry, f"perturbations.{index}")])
    controller = configured("controller", config["controller"], "controller")
    textures = TextureChoices(texture_choice(registry, config["textures"]["train"],
                                             "textures.train"),
                              texture_choice(registry, config["textures"]["test"],
                                             "textures.test"))
    job = JobSpec(config["scenario"], config["condition"], backend, textures,
                  run.protocol, perturbations,
                  ControllerChoice(controller.name, controller.params,
                                   config["controller"]["label"]),
                  SeedChoice(config["seed"]["root"], config["seed"]["index"]))
    if job.key != run.job_key:
        raise ComponentError(f"run {run.id}: its components no longer read back as they were "
                             f"stored (a plugin's parameters changed?)")
    return job


@contextmanager
def restored(store: ResultStore, run: RunRow, registry: Registry) -> Iterator[Components]:
    """The run's components with the controller's stored state loaded (if it stored one);
    the backend is closed on exit."""
    job = stored_job(run, registry)
    stored = STATE_FILE in set(store.artifact_names(run.id))
    parts = build_components(job, registry, restoring=stored)
    try:
        if stored:
            with tempfile.TemporaryDirectory(prefix="vbench-") as folder:
                state = Path(folder) / STATE_FILE
                state.write_bytes(store.artifact(run.id, STATE_FILE))
                parts.controller.load_state(state)
        yield parts
    finally:
        parts.backend.close()
