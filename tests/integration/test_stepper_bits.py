"""The protocol's results bit for bit: every metric, series and artifact of short runs
of tests/data/stepper/scenario.toml against expected.json.

expected.json was written by the code before the protocol stepper, with
``python tests/integration/test_stepper_bits.py --write``; rewrite it only when a change
means to change the numbers.
"""

from __future__ import annotations

import hashlib
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

from vbench._cli.cli import main
from vbench._engine.results import ResultStore

DATA = Path(__file__).resolve().parent.parent / "data" / "stepper"
SCENARIO, EXPECTED = DATA / "scenario.toml", DATA / "expected.json"


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def snapshot(db: Path) -> dict[str, Any]:
    """Each run's metrics (exact, as float.hex) and its series' and artifacts' digests."""
    out: dict[str, Any] = {}
    with ResultStore(db) as store:
        for run in store.runs():
            out[f"{run.condition}/{run.controller}/{run.seed_index}"] = {
                "metrics": {name: float(value).hex()
                            for name, value in sorted(run.metrics.items())},
                "series": {name: digest(store.series(run.id, name).tobytes())
                           for name in sorted(store.series_names(run.id))},
                "artifacts": {name: digest(store.artifact(run.id, name))
                              for name in sorted(store.artifact_names(run.id))}}
    return out


def run_scenario(folder: Path) -> dict[str, Any]:
    db = folder / "runs.db"
    assert main(["run", str(SCENARIO), "--db", str(db), "--no-progress"]) == 0
    return snapshot(db)


def test_the_runs_match_the_code_before_the_stepper(tmp_path: Path) -> None:
    expected = json.loads(EXPECTED.read_text(encoding="utf-8"))
    found = run_scenario(tmp_path)
    assert sorted(found) == sorted(expected)
    for run, values in expected.items():
        assert found[run] == values, run


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    with tempfile.TemporaryDirectory() as folder:
        EXPECTED.write_text(json.dumps(run_scenario(Path(folder)), indent=1, sort_keys=True)
                            + "\n", encoding="utf-8")
