"""The job record both ways: each key version's form, read back typed, and a store's
version."""

from __future__ import annotations

import hashlib
import sqlite3
from dataclasses import replace
from pathlib import Path

import pytest

from vbench._engine.job_record import KEY_VERSION, decode_job, version1_form, versioned_form
from vbench._engine.jobs import JobOrigin, JobResult
from vbench._engine.results import ResultStore
from vbench._engine.scenario import load_scenario
from vbench._host.plugins import Registry

#: Version-2 keys of shipped scenarios (hash of the jobs' keys, in order): a change that
#: moves them makes every new store's runs run again.
VERSION2_KEYS = {
    "control.toml": "15ddb0276b02c857",
    "recovery.toml": "d9f925c3fbaee620",
    "drift.toml": "71a68a96693952bf",
    "scene3d.toml": "79aa479bf35a5cac",
}


def shipped(name: str) -> Path:
    """A shipped scenario, skipped (naming the extra) when its backend is not installed."""
    from support import SCENARIOS, require

    if name == "scene3d.toml":
        require("mujoco", "mujoco")
    return Path(SCENARIOS / name)


@pytest.mark.parametrize("name", sorted(VERSION2_KEYS))
def test_version_2_keys_stay_put(registry: Registry, name: str) -> None:
    keys = [job.key for job in load_scenario(shipped(name), registry).jobs()]
    assert hashlib.sha256(",".join(keys).encode()).hexdigest()[:16] == VERSION2_KEYS[name]


@pytest.mark.parametrize("version", [1, 2])
@pytest.mark.parametrize("name", ["recovery.toml", "drift.toml", "scene3d.toml",
                                  "classic_pan.toml"])
def test_every_shipped_form_reads_back_to_itself(registry: Registry, version: int,
                                                 name: str) -> None:
    for job in load_scenario(shipped(name), registry).jobs(version):
        stored = decode_job(job.canonical())
        assert stored.key_version == version and stored.key == job.key
        assert stored.form() == job.canonical()
        assert stored.protocol == job.protocol
        assert [p.schedule for p in stored.perturbations] == [
            p.schedule for p in job.perturbations]


def test_version_1_leaves_out_what_it_always_did(registry: Registry) -> None:
    from support import SCENARIOS

    (job, *_) = load_scenario(SCENARIOS / "recovery.toml", registry).jobs()
    clean = job.canonical()
    assert clean["key_version"] == 2 and clean["backend"]["params"]["scene"] is None
    assert clean["protocol"]["train"]["enabled"] is True
    old = version1_form(clean)
    assert "key_version" not in old and "scene" not in old["backend"]["params"]
    assert "enabled" not in old["protocol"]["train"]
    assert "texture_draw" not in old["protocol"]["train"]
    assert old["protocol"]["test"]["texture_draw"] == "cycle"  # not the old value: kept
    (insult,) = old["perturbations"]
    assert insult["offset"] == 200_000 and "ramp" not in insult
    assert decode_job(old).perturbations[0].schedule == job.perturbations[0].schedule


def test_an_unknown_key_version_is_refused() -> None:
    with pytest.raises(ValueError, match="key version 9"):
        versioned_form({"key_version": 9})


def test_a_store_knows_its_key_version(tmp_path: Path, registry: Registry) -> None:
    from support import SCENARIOS

    db = tmp_path / "new.db"
    with ResultStore(db) as store:
        assert store.key_version == KEY_VERSION
    with sqlite3.connect(db) as connection:  # as a store from before key versions
        connection.execute("DELETE FROM meta WHERE key = 'key_version'")
    (job, *_) = load_scenario(SCENARIOS / "control.toml", registry).jobs()
    with ResultStore(db) as store:
        assert store.key_version == 1
        with pytest.raises(Exception, match="keyed at version 1, not 2"):
            store.record_finished(job, JobResult({}, {}), JobOrigin("x", None))
    with sqlite3.connect(db) as connection:
        connection.execute("INSERT INTO meta VALUES ('key_version', '7')")
    with pytest.raises(Exception, match="keyed at version 7"):
        ResultStore(db)


@pytest.mark.parametrize("version", [1, 2])
def test_a_parameter_added_later_keys_a_job_only_when_set(registry: Registry,
                                                          version: int) -> None:
    """Blur's ``support`` came after runs were stored: at its default (3 sigma, what those
    runs had) a job keeps its key; set otherwise, it is another job, and it reads back."""
    from vbench._engine.jobs import keyed_params
    from vbench_perturbations import BlurParams

    assert keyed_params(BlurParams(sigma=4.0)) == {"sigma": 4.0}
    assert keyed_params(BlurParams(sigma=4.0, support=2.0)) == {"sigma": 4.0, "support": 2.0}
    base = load_scenario(shipped("blur_sweep.toml"), registry).jobs(version)[0]
    assert base.perturbations and base.perturbations[0].name == "blur"
    insult = base.perturbations[0]
    for support, same in ((3.0, True), (2.0, False)):
        params = insult.params.model_copy(update={"support": support})
        job = replace(base, perturbations=(replace(insult, params=params),))
        assert (job.key == base.key) is same
        assert decode_job(job.canonical()).key == job.key
