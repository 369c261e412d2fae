"""Submissions: an honest record verifies bit for bit, an edited one fails with its diff,
what is not a record (or needs a plugin not here) exits 2, and the site marks both."""

from __future__ import annotations

import importlib.resources
import json
from pathlib import Path

import pytest
from support import require

from vbench._cli.cli import main
from vbench._shipping.submission import SubmissionRecord, json_schema, read_submission

SHORT = ["--set", "scenario.seeds=2", "--set", "protocol.train.iterations=300",
         "--set", "protocol.test.iterations=200", "--no-progress"]


@pytest.fixture(scope="module")
def submitted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A record of the shipped control (the AEC, learning), shortened: 2 seeds."""
    folder = tmp_path_factory.mktemp("submission")
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(folder)
        assert main(["run", "control", *SHORT]) == 0
        assert main(["submit", "--out", "record.json", "--submitter", "tester"]) == 0
    return folder / "record.json"


def _copy(record: Path, target: Path, edit: dict[str, object] | None = None) -> Path:
    body = json.loads(record.read_text())
    body["verifications"] = []
    if edit:
        body.update(edit)
    target.write_text(json.dumps(body))
    return target


def test_the_record_holds_what_a_check_needs(submitted: Path) -> None:
    record = read_submission(submitted)
    assert record.scenario.name == "control" and "[scenario]" in record.scenario.document
    assert {p.name for p in record.plugins} >= {"aec", "planar", "textures"}
    assert record.provenance.numerics and record.provenance.cpu
    assert record.seed_indices() == [0, 1]
    assert all("test_median" in run.metrics for run in record.runs)
    assert all("controller_state" in {item.name for item in run.artifacts}
               for run in record.runs)
    assert json_schema()["title"].startswith("vbench submission record")
    shipped = importlib.resources.files("vbench._shipping") / "submission.schema.json"
    assert json.loads(shipped.read_text()) == json.loads(json.dumps(json_schema()))


def test_an_honest_record_verifies_and_is_stamped(submitted: Path, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    honest = _copy(submitted, tmp_path / "honest.json")
    assert main(["verify", str(honest), "--by", "referee"]) == 0
    assert "verified: seed(s)" in capsys.readouterr().out
    record = read_submission(honest)
    assert [v.by for v in record.verified_by()] == ["referee"]


def test_an_edited_metric_fails_with_its_diff(submitted: Path, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    body = json.loads(submitted.read_text())
    for run in body["runs"]:  # the drawn seed is one of them: edit the metric in each
        run["metrics"]["test_median"] *= 0.5
    edited = _copy(submitted, tmp_path / "edited.json", {"runs": body["runs"]})
    assert main(["verify", str(edited)]) == 1
    err = capsys.readouterr().err
    assert "mismatch: default / aec / seed" in err and "test_median: recorded" in err
    assert "NOT verified: 1 metric(s) differ" in err
    assert not read_submission(edited).verifications


def test_what_cannot_be_verified_exits_2(submitted: Path, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    truncated = tmp_path / "truncated.json"
    truncated.write_text(submitted.read_text()[:400])
    assert main(["verify", str(truncated)]) == 2
    assert "not a vbench submission record: not JSON" in capsys.readouterr().err
    plugins = [*json.loads(submitted.read_text())["plugins"],
               {"name": "ros9", "distribution": "vbench-ros9", "version": "1.0"}]
    foreign = _copy(submitted, tmp_path / "foreign.json", {"plugins": plugins})
    assert main(["verify", str(foreign)]) == 2
    assert "plugin 'ros9' is not installed" in capsys.readouterr().err
    other = tmp_path / "other.json"
    other.write_text('{"format": "something-else"}')
    assert main(["verify", str(other)]) == 2
    body = json.loads(submitted.read_text())
    body["scenario"]["name"] = "../escape"
    for run in body["runs"]:
        run["config"]["scenario"] = "../escape"
    climbing = _copy(submitted, tmp_path / "climbing.json",
                     {"scenario": body["scenario"], "runs": body["runs"]})
    assert main(["verify", str(climbing)]) == 2
    assert "scenario.name: Value error, '../escape' climbs out" in capsys.readouterr().err


def test_the_site_marks_verified_and_unverified_records(
        submitted: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # no results/vbench.db here: the records alone
    folder = tmp_path / "records"
    folder.mkdir()
    verified = _copy(submitted, folder / "verified.json")
    assert main(["verify", str(verified), "--by", "referee"]) == 0
    body = json.loads(submitted.read_text())
    for run in body["runs"]:
        run["controller"] = "aec-theirs"
        run["config"]["controller"]["label"] = "aec-theirs"
    _copy(submitted, folder / "unverified.json",
          {"runs": body["runs"], "submitter": "someone"})
    out = tmp_path / "board"
    assert main(["leaderboard", "--records", str(folder), "--out", str(out),
                 "--no-figures"]) == 0
    page = (out / "control.html").read_text()
    assert 'class="mark verified">verified by referee on' in page
    assert 'class="mark unverified">unverified: submitted by someone' in page
    assert SubmissionRecord.model_validate(json.loads(verified.read_text())).verified_by()


def test_a_record_of_gl_runs_names_the_renderer(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    require("mujoco", "mujoco")
    monkeypatch.chdir(tmp_path)
    assert main(["run", "smoke", "--set", "backend.name=mujoco", "--set",
                 "protocol.train.iterations=200", "--set", "protocol.test.iterations=100",
                 "--no-progress"]) == 0
    assert main(["submit", "--out", "gl.json"]) == 0
    record = read_submission(tmp_path / "gl.json")
    assert record.provenance.gl_renderer  # vendor, renderer and version of the GL context
    assert {p.name for p in record.plugins} >= {"mujoco", "classic", "textures"}
