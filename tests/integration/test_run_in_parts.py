"""`vbench run --condition/--controller`: a scenario run in parts adds up to the whole."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from support import write_scenario

from vbench._cli.cli import main

TWO_BY_TWO = """
[scenario]
name = "parts"
seeds = 2

[protocol.train]
iterations = 300

[protocol.test]
iterations = 50

[[controllers]]
name = "random"
label = "random-a"

[[controllers]]
name = "random"
label = "random-b"

[[conditions]]
id = "clean"

[[conditions]]
id = "tilt1"
perturbations = [{ name = "tilt", params = { angle = 1.0 } }]
"""


def _finished(db: str, capsys: pytest.CaptureFixture[str]) -> list[tuple[str, str, int]]:
    capsys.readouterr()
    assert main(["results", "--db", db, "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    return sorted((row["condition"], row["controller"], row["seed"]) for row in rows)


def test_parts_keep_the_keys_of_the_whole(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    scenario, db = str(write_scenario(tmp_path, TWO_BY_TWO)), str(tmp_path / "r.db")
    assert main(["run", scenario, "--db", db, "--condition", "tilt1",
                 "--controller", "random-b", "--no-progress"]) == 0
    assert "2 job(s) (picked of 8)" in capsys.readouterr().err
    assert _finished(db, capsys) == [("tilt1", "random-b", 0), ("tilt1", "random-b", 1)]
    # the whole scenario afterwards runs only what the part left
    assert main(["run", scenario, "--db", db, "--no-progress"]) == 0
    err = capsys.readouterr().err
    assert "8 job(s)" in err and "2 already finished" in err and "6 finished" in err
    assert len(_finished(db, capsys)) == 8


def test_a_condition_or_label_in_no_scenario_is_named(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    scenario, db = str(write_scenario(tmp_path, TWO_BY_TWO)), tmp_path / "r.db"
    assert main(["run", scenario, "--db", str(db), "--condition", "tilt2"]) == 2
    err = capsys.readouterr().err
    assert "--condition 'tilt2': in none of the scenarios (they have: clean, tilt1)" in err
    assert main(["run", scenario, "--db", str(db), "--controller", "random"]) == 2
    assert "--controller 'random'" in capsys.readouterr().err
    assert not db.exists()  # nothing was written
