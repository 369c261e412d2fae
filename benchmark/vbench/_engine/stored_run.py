"""A finished run rebuilt from the store: its job, typed again, and its components with the
learned state loaded (to probe it, or to test it again)."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from vbench._engine.job_record import StoredComponent, StoredJob
from vbench._engine.job_run import STATE_FILE, Components, build_components
from vbench._engine.jobs import (
    Configured,
    ControllerChoice,
    JobSpec,
    PerturbationChoice,
    SeedChoice,
    TextureChoices,
)
from vbench._engine.results import ResultStore, RunRow
from vbench._host.plugins import ComponentKind, Registry
from vbench._host.textures import texture_choice
from vbench.errors import ComponentError


def stored_job(run: RunRow, registry: Registry) -> JobSpec:
    """The job of a stored run, every component's parameters validated again."""
    job = job_of(run.config, registry)
    if job.key != run.job_key:
        raise ComponentError(f"run {run.id}: {CHANGED}")
    return job


#: Why a stored job's key is not what it was stored under.
CHANGED = ("its components no longer read back as they were stored (a plugin's parameters "
           "changed?)")


def job_of(stored: StoredJob, registry: Registry) -> JobSpec:
    """A stored job's :class:`JobSpec`, every component's parameters validated again (its
    key is the stored one unless a plugin changed)."""

    def configured(kind: ComponentKind, entry: StoredComponent, location: str) -> Configured:
        spec = registry.get(kind, entry.name)
        return Configured(entry.name, spec.parse(entry.params, location))

    backend = configured("backend", stored.backend, "backend")
    perturbations = tuple(
        PerturbationChoice(found.name, found.params, entry.schedule)
        for index, entry in enumerate(stored.perturbations)
        for found in [configured("perturbation", entry, f"perturbations.{index}")])
    controller = configured("controller", stored.controller, "controller")
    textures = TextureChoices(*(texture_choice(registry, _reference(stored, role),
                                               f"textures.{role}")
                                for role in ("train", "test")))
    return JobSpec(stored.scenario, stored.condition, backend, textures, stored.protocol,
                   perturbations, ControllerChoice(controller.name, controller.params,
                                                   stored.controller.label),
                   SeedChoice(stored.root_seed, stored.seed_index), stored.key_version)


def _reference(stored: StoredJob, role: str) -> str | dict[str, Any]:
    reference = stored.textures.reference(role)
    return reference if isinstance(reference, str) else reference.to_json()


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
