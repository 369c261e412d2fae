"""A store written before key versions (tests/data/keys_v1, made by that code) reads,
reports and resumes as it did; a new store keys its jobs at version 2."""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

import pytest
from rich.console import Console

from vbench._cli.cli import main
from vbench._engine.job_record import KEY_VERSION, decode_job
from vbench._engine.results import ResultStore
from vbench._engine.scenario import load_scenario
from vbench._engine.scenario_run import run_scenario
from vbench._host.plugins import Registry
from vbench._shipping.submission import read_submission
from vbench._shipping.verify import verify

FIXTURE = Path(__file__).parents[1] / "data" / "keys_v1"
SCENARIO = FIXTURE / "scenario.toml"


@pytest.fixture
def old_store(tmp_path: Path) -> Path:
    db = tmp_path / "results.db"
    shutil.copyfile(FIXTURE / "results.db", db)
    return db


def stored_forms(db: Path) -> dict[str, dict[str, object]]:
    with sqlite3.connect(db) as connection:
        return {key: json.loads(text) for key, text in
                connection.execute("SELECT job_key, config_json FROM runs")}


def test_an_old_store_reads_its_jobs_typed_at_version_1(old_store: Path) -> None:
    forms = stored_forms(old_store)
    with ResultStore(old_store) as store:
        assert store.key_version == 1
        runs = store.runs()
    assert len(runs) == 8 and {run.status for run in runs} == {"finished"}
    for run in runs:
        assert run.config.key_version == 1 and run.config.key == run.job_key
        assert run.config.form() == forms[run.job_key]  # bit for bit as stored
    insult = next(run.config for run in runs if run.condition.startswith("insult"))
    (tilt,) = insult.perturbations
    assert (tilt.name, tilt.schedule.onset, tilt.schedule.offset) == ("tilt", 20, 160)
    assert tilt.schedule.ramp is not None and tilt.schedule.ramp.iterations == (40, 120)
    assert insult.backend.name == "planar" and "scene" not in insult.backend.params
    assert insult.protocol.train.texture_draw == "replacement"
    assert {run.config.label for run in runs} == {"random", "zdf"}


def test_an_old_store_resumes_with_its_old_keys(old_store: Path, registry: Registry) -> None:
    before = stored_forms(old_store)
    with ResultStore(old_store) as store:
        summary = run_scenario(load_scenario(SCENARIO, registry), store, registry,
                               console=Console(quiet=True))
    assert (summary.total, summary.skipped, summary.finished) == (8, 8, 0)
    assert stored_forms(old_store) == before


def test_an_old_store_reports_as_it_did(old_store: Path, tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "board"
    assert main(["leaderboard", "--db", str(old_store), "--out", str(out),
                 "--no-figures"]) == 0
    expected = FIXTURE / "expected"
    for made, kept in (("keys_v1.csv", "keys_v1.csv"), ("keys_v1.html", "keys_v1.html"),
                       ("README.md", "README.md"), ("data/keys_v1.json", "keys_v1.json")):
        assert (out / made).read_bytes() == (expected / kept).read_bytes(), made
    capsys.readouterr()
    for form in ("csv", "json"):
        assert main(["results", "--db", str(old_store), "--format", form]) == 0
        assert capsys.readouterr().out == (expected / f"results.{form}").read_bytes().decode()


def test_an_old_submission_record_still_verifies(registry: Registry) -> None:
    record = read_submission(FIXTURE / "submission.json")
    assert all(decode_job(run.config).key == run.job_key for run in record.runs)
    outcome = verify(record, registry, seeds=1, workers=1)
    assert outcome.verified and outcome.runs == 8


def test_a_new_store_keys_its_jobs_at_version_2(tmp_path: Path, registry: Registry) -> None:
    scenario = load_scenario(SCENARIO, registry, ['controllers=[{name = "random"}]'])
    with ResultStore(tmp_path / "new.db") as store:
        assert store.key_version == KEY_VERSION == 2
        first = run_scenario(scenario, store, registry, console=Console(quiet=True))
        again = run_scenario(scenario, store, registry, console=Console(quiet=True))
        runs = store.runs()
    assert (first.finished, again.finished, again.skipped) == (4, 0, 4)
    old = {job.condition for job in scenario.jobs(1)}
    new = {run.condition for run in runs}
    assert len(new) == 4 and not old & new  # the hashed labels: SHA-256 now, SHA-1 before
    for run in runs:
        form = run.config.form()
        assert form["key_version"] == 2 and run.config.key == run.job_key
        assert form["backend"]["params"]["scene"] is None  # type: ignore[index]
        assert "enabled" in form["protocol"]["train"]  # type: ignore[index]
        for entry in form["perturbations"]:  # type: ignore[attr-defined]
            assert {"offset", "ramp"} <= set(entry)


def test_a_record_whose_config_is_no_job_is_refused_by_name(tmp_path: Path) -> None:
    from vbench.errors import VbenchError

    body = json.loads((FIXTURE / "submission.json").read_text(encoding="utf-8"))
    del body["runs"][1]["config"]["protocol"]
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(body), encoding="utf-8")
    with pytest.raises(VbenchError, match=r"broken\.json: .*runs\.1\.config is not a job's "
                                          r"stored form \(KeyError: 'protocol'\)"):
        read_submission(broken)
