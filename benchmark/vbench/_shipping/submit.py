"""A submission record built from a results database (``vbench submit``)."""

from __future__ import annotations

import getpass
import math
import socket
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

from vbench._engine import startfiles
from vbench._engine.job_run import RECORDED_DISTRIBUTIONS
from vbench._engine.results import ResultStore, RunRow
from vbench._engine.stored_run import stored_job
from vbench._host.plugins import ComponentKind, Registry
from vbench._reporting.leaderboard import checkpoint_values
from vbench._shipping import catalog
from vbench._shipping.submission import (
    FileHash,
    MachineProvenance,
    PluginVersion,
    ScenarioDocument,
    Software,
    SubmissionRecord,
    SubmittedRun,
    sha256_bytes,
)
from vbench.errors import VbenchError


def now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def who() -> str:
    """``user@host``: the default submitter and verifier."""
    try:
        user = getpass.getuser()
    except (KeyError, OSError):
        user = "unknown"
    return f"{user}@{socket.gethostname()}"


def _number(value: float) -> float | None:
    return None if isinstance(value, float) and math.isnan(value) else float(value)


def _choose_scenario(store: ResultStore, scenario: str | None) -> str:
    names = store.scenarios()
    if scenario is None:
        if len(names) != 1:
            raise VbenchError(f"{store.path}: holds {len(names)} scenarios "
                              f"({', '.join(names) or 'none'}); pick one with --scenario")
        return names[0]
    if scenario not in names:
        raise VbenchError(f"{store.path}: no runs of scenario {scenario!r} (there: "
                          f"{', '.join(names) or 'none'})")
    return scenario


def _document(name: str, runs: list[RunRow]) -> ScenarioDocument:
    files = sorted({run.scenario_file for run in runs if run.scenario_file})
    candidates = [Path(file) for file in files]
    shipped = catalog.shipped_path(name)
    if shipped is not None and shipped.name in {Path(file).name for file in files}:
        candidates.append(shipped)  # e.g. run as scenarios/NAME.toml from a checkout
    for path in candidates:
        if path.is_file():
            data = path.read_bytes()
            return ScenarioDocument(name=name, file=str(path), document=data.decode("utf-8"),
                                    sha256=sha256_bytes(data))
    raise VbenchError(f"scenario {name!r}: its file ({', '.join(files) or 'unknown'}) is gone; "
                      f"a record holds the scenario document, so put the file back there")


def _start_files(run: RunRow, registry: Registry) -> list[FileHash]:
    job = stored_job(run, registry)
    out = []
    params = [job.backend.params, job.controller.params,
              *(item.params for item in job.perturbations)]
    for item in params:
        expanded = startfiles.for_seed(item, job.seed.index)
        for field in startfiles.start_fields(type(expanded)):
            value = getattr(expanded, field)
            if not isinstance(value, str):
                continue
            path = Path(value)
            if not path.is_file():
                raise VbenchError(f"run {run.id} ({run.condition} / {run.controller} / seed "
                                  f"{run.seed_index}): its start file {value} is gone; a "
                                  f"record names the hash of each, so put it back there")
            out.append(FileHash(name=value, sha256=sha256_bytes(path.read_bytes())))
    return out


def _plugins(runs: list[RunRow], registry: Registry) -> list[PluginVersion]:
    """The plugins whose components the runs used, at the versions the runs recorded."""
    used: set[str] = set()
    for run in runs:
        config = run.config
        components: list[tuple[ComponentKind, str]] = [("backend", config.backend.name),
                      ("controller", config.controller.name),
                      *(("perturbation", item.name) for item in config.perturbations)]
        for role in ("train", "test"):
            texture = config.textures.reference(role)
            name = texture if isinstance(texture, str) else texture.name
            components.append(("texture_set", name.partition(":")[0]))
        for kind, name in components:
            used.add(registry.get(kind, name).plugin)
    out = []
    for plugin in sorted(used):
        recorded = {run.versions.get(plugin) for run in runs} - {None}
        if len(recorded) > 1:
            raise VbenchError(f"plugin {plugin!r}: the runs were made with several versions "
                              f"({', '.join(sorted(str(v) for v in recorded))}); submit runs "
                              f"of one version")
        text = recorded.pop() if recorded else registry.plugin_versions()[plugin]
        distribution, _, version = str(text).rpartition(" ")
        out.append(PluginVersion(name=plugin, distribution=distribution, version=version))
    return out


def _renderer(versions: dict[str, str]) -> str | None:
    """What rendered a run's images, as its backend recorded it (mujoco: the GL context's
    vendor, renderer and version; pybullet: TinyRenderer); None where nothing did."""
    if "gl_renderer" in versions:
        return (f"{versions.get('gl_vendor', '?')} {versions['gl_renderer']} "
                f"({versions.get('gl_version', '?')})")
    return versions.get("renderer")


def _provenance(runs: list[RunRow]) -> MachineProvenance:
    first = runs[0].versions
    for key in ("cpu", "numerics"):
        values = {run.versions.get(key) for run in runs}
        if len(values) > 1:
            listed = ", ".join(sorted(str(value) for value in values))
            raise VbenchError(f"the runs were made under several {key} ({listed}); submit "
                              f"the runs of one machine")
    renderers = {renderer for run in runs if (renderer := _renderer(run.versions))}
    gl = ", ".join(sorted(renderers)) or None
    return MachineProvenance(
        cpu=first.get("cpu", "unknown"), numerics=first.get("numerics", "unknown"),
        python=first.get("python", "unknown"),
        libraries={name: first[name] for name in RECORDED_DISTRIBUTIONS if name in first},
        gl_renderer=gl, host=runs[0].host)


def build_submission(store: ResultStore, registry: Registry, scenario: str | None,
                     submitter: str) -> SubmissionRecord:
    """The record of one scenario's finished runs in ``store``."""
    name = _choose_scenario(store, scenario)
    runs = store.runs(scenario=name, status="finished")
    if not runs:
        raise VbenchError(f"{store.path}: scenario {name!r} has no finished runs")
    revisions = {run.git_revision for run in runs}
    if len(revisions) > 1:
        raise VbenchError(f"scenario {name!r}: runs from several code revisions ("
                          f"{', '.join(sorted(str(r) for r in revisions))}); submit runs of one")
    entries = []
    for run in runs:
        metrics = {**run.metrics, **checkpoint_values(store, run)}
        artifacts = [FileHash(name=item, sha256=sha256_bytes(store.artifact(run.id, item)))
                     for item in store.artifact_names(run.id)]
        entries.append(SubmittedRun(
            job_key=run.job_key, condition=run.condition, controller=run.controller,
            seed_index=run.seed_index, config=run.config.form(),
            metrics={key: _number(value) for key, value in sorted(metrics.items())},
            artifacts=artifacts, start_files=_start_files(run, registry),
            finished_at=run.finished_at, duration_s=run.duration_s))
    vbench_version = runs[0].versions.get("executors", "").rpartition(" ")[2] or \
        metadata.version("vbench")
    return SubmissionRecord(
        created_at=now(), submitter=submitter, scenario=_document(name, runs),
        vbench=Software(version=vbench_version, git_revision=revisions.pop()),
        plugins=_plugins(runs, registry), provenance=_provenance(runs), runs=entries)
