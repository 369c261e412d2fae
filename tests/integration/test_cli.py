"""The command line end to end: run the smoke scenario, read results, exit codes."""

from __future__ import annotations

import csv
import io
import json
import re
from pathlib import Path

import pytest
from support import SCENARIOS, write_scenario

from vbench._cli.cli import main


def test_run_smoke_then_results_in_every_format(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    db = str(tmp_path / "r.db")
    assert main(["run", str(SCENARIOS / "smoke.toml"), "--db", db]) == 0
    err = capsys.readouterr().err
    assert "1 finished, 0 failed" in err and "ame_final=" in err
    assert main(["results", "--db", db, "--format", "json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert (row["scenario"], row["condition"], row["controller"], row["backend"],
            row["seed"], row["status"]) == ("smoke", "default", "random", "planar", 0,
                                            "finished")
    assert 3.0 < row["ame_final"] < 12.0 and 3.0 < row["test_median"] < 12.0
    assert row["versions"]["planar"].startswith("vbench ") and row["git_revision"] != ""
    assert main(["results", "--db", db, "--format", "csv"]) == 0
    (line,) = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert line["status"] == "finished" and float(line["ame_final"]) == row["ame_final"]
    assert main(["results", "--db", db]) == 0
    assert "smoke" in capsys.readouterr().out
    # a rerun resumes: nothing left to do
    assert main(["run", str(SCENARIOS / "smoke.toml"), "--db", db]) == 0
    assert "1 already finished" in capsys.readouterr().err


def test_invalid_input_exits_2_without_a_traceback(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    bad = write_scenario(tmp_path, "[[controllers]]\nname = 'random'\nparms = {}\n")
    assert main(["run", str(bad), "--db", str(tmp_path / "r.db")]) == 2
    err = capsys.readouterr().err
    assert "controllers.0.parms: unknown key; did you mean 'params'?" in err
    assert "Traceback" not in err
    assert main(["validate", str(tmp_path / "missing.toml")]) == 2
    assert "scenario file not found" in capsys.readouterr().err
    assert main(["results", "--db", str(tmp_path / "none.db")]) == 2
    assert "no results database" in capsys.readouterr().err
    assert main(["run"]) == 2
    assert main(["nonsense"]) == 2


def test_validate_lists_conditions_and_jobs(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", str(SCENARIOS / "random_baseline.toml")]) == 0
    out = capsys.readouterr().out
    assert "ok" in out and "5 seed(s) -> 5 job(s)" in out


def test_help_for_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    for command in ([], ["run"], ["validate"], ["plugins"], ["results"]):
        assert main([*command, "--help"]) == 0
    assert "--set KEY=VALUE" in capsys.readouterr().out


def test_plugins_json_describes_components_and_parameters(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plugins", "--json"]) == 0
    described = json.loads(capsys.readouterr().out)
    assert described["failures"] == []
    planar = next(p for p in described["plugins"] if p["name"] == "planar")
    (backend,) = planar["components"]
    assert backend["kind"] == "backend" and "focal_px" in backend["params"]["properties"]


def test_leaderboard_tables_and_figures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    db = str(tmp_path / "r.db")
    assert main(["run", str(SCENARIOS / "smoke.toml"), "--db", db, "--set",
                 "scenario.seeds=3"]) == 0
    out = tmp_path / "board"
    assert main(["leaderboard", "--db", db, "--out", str(out)]) == 0
    table = (out / "README.md").read_text()
    assert "| default | random | 3 |" in table and "[" in table
    assert (out / "smoke.csv").read_text().startswith("scenario,condition,controller")
    assert (out / "smoke_ame.png").stat().st_size > 1000
    assert (out / "smoke_test.png").stat().st_size > 1000
    assert (out / "smoke_seeds.png").stat().st_size > 1000  # three seeds: dots per seed
    assert "smoke_seeds.png" in (out / "smoke.html").read_text()
    assert 'href="smoke.html"' in (out / "index.html").read_text()
    assert '<table class="results sortable">' in (out / "smoke.html").read_text()
    assert (out / "data" / "smoke.json").is_file() and (out / "assets" / "site.css").is_file()
    assert not (out / "smoke_diagnostics.png").exists()  # the random policy reports none
    assert main(["leaderboard", "--db", db, "--scenario", "nope", "--out", str(out)]) == 2
    assert "no finished runs of nope" in capsys.readouterr().err


def test_leaderboard_of_several_databases(tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    first, second = str(tmp_path / "a.db"), str(tmp_path / "b.db")
    smoke = str(SCENARIOS / "smoke.toml")
    assert main(["run", smoke, "--db", first]) == 0
    assert main(["run", smoke, "--db", second, "--set", "scenario.name=other"]) == 0
    out = tmp_path / "board"
    assert main(["leaderboard", "--db", first, "--db", second, "--out", str(out),
                 "--no-figures"]) == 0
    table = (out / "README.md").read_text()
    assert "## other" in table and "## smoke" in table
    assert (out / "other.csv").exists() and (out / "smoke.csv").exists()
    same = f"{tmp_path}/./a.db"  # the same file, spelled otherwise
    assert main(["leaderboard", "--db", first, "--db", same, "--out", str(out)]) == 0
    assert main(["run", smoke, "--db", second]) == 0
    assert main(["leaderboard", "--db", first, "--db", second, "--out", str(out)]) == 2
    assert f"scenario 'smoke' has runs in both {first} and {second}" in capsys.readouterr().err


def test_a_publication_keeps_the_sections_of_the_other_scenarios(tmp_path: Path) -> None:
    """Publishing one database updates its scenarios' sections and keeps the others'."""
    first, second = str(tmp_path / "a.db"), str(tmp_path / "b.db")
    smoke = str(SCENARIOS / "smoke.toml")
    assert main(["run", smoke, "--db", first]) == 0
    assert main(["run", smoke, "--db", second, "--set", "scenario.name=other"]) == 0
    out = tmp_path / "board"
    assert main(["leaderboard", "--db", first, "--out", str(out), "--no-figures"]) == 0
    assert main(["leaderboard", "--db", second, "--out", str(out), "--no-figures"]) == 0
    table = (out / "README.md").read_text()
    assert table.startswith("# vbench leaderboard\n")
    assert table.index("## other") < table.index("## smoke")  # in order of name
    assert "| default | random | 1 |" in table.split("## smoke")[1]
    page = (out / "index.html").read_text()
    assert 'href="other.html"' in page and 'href="smoke.html"' in page  # both records kept
    assert page.count("<!doctype html>") == 1
    assert main(["leaderboard", "--db", second, "--out", str(out), "--no-figures"]) == 0
    assert (out / "README.md").read_text() == table  # publishing again changes nothing
    assert (out / "index.html").read_text() == page
    assert main(["run", smoke, "--db", first, "--set", "scenario.seeds=2"]) == 0
    assert main(["leaderboard", "--db", first, "--out", str(out), "--no-figures"]) == 0
    table = (out / "README.md").read_text()
    assert "| default | random | 2 |" in table.split("## smoke")[1] and "## other" in table
    assert table.count("## smoke") == 1 and 'href="other.html"' in (out / "index.html"
                                                                    ).read_text()
    assert "<td>random</td><td data-sort=\"2\">2</td>" in (out / "smoke.html").read_text()


def test_landscape_probes_stored_controllers(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    scenario = write_scenario(tmp_path, """
        [scenario]
        name = "probe"
        seeds = 2
        [protocol.train]
        iterations = 300
        [protocol.test]
        iterations = 100
        [[controllers]]
        name = "aec"
        [[controllers]]
        name = "correlation"
        [[controllers]]
        name = "random"
        """)
    db = str(tmp_path / "r.db")
    assert main(["run", str(scenario), "--db", db]) == 0
    out = tmp_path / "board"
    assert main(["landscape", "--db", db, "--offsets", "-1:1:0.5", "--depths", "0.5",
                 "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    rests = re.findall(r"default / correlation / seed \d: ([-+][\d.]+)", printed)
    assert len(rests) == 2 and all(abs(float(rest)) < 0.05 for rest in rests)  # calibrated
    rows = list(csv.DictReader(io.StringIO((out / "probe_landscape.csv").read_text())))
    names = {(row["controller"], row["name"]) for row in rows}
    assert ("aec", "error_fine") in names and ("correlation", "disparity_px") in names
    assert not any(controller == "random" for controller, _ in names)  # nothing to probe
    assert len(rows) == 2 * 5 * (4 + 3)  # seeds x offsets x (aec + correlation values)
    assert all(row["stimuli"] == "5" for row in rows)  # the 5 held-out textures at 0.5 m
    assert (out / "probe_landscape.png").stat().st_size > 1000
    assert main(["leaderboard", "--db", db, "--out", str(out)]) == 0
    assert (out / "probe_diagnostics.png").stat().st_size > 1000  # the AEC's errors, etc.
    assert main(["landscape", "--db", db, "--offsets", "1:0:1"]) == 2
    assert "--offsets: offsets '1:0:1'" in capsys.readouterr().err
    assert main(["landscape", "--db", db, "--controller", "random"]) == 2
    assert "reports anything to probe" in capsys.readouterr().err
    assert main(["landscape", "--db", str(tmp_path / "none.db")]) == 2


def test_fixation_says_where_stored_controllers_rest_and_what_they_see(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The calibrated correlation rests on the target at every depth, with the plane in
    view; at 3 m the gray surround fills half its window. One never confident enough to
    move has no rest; the random policy looks at nothing: its run is skipped, saying so."""
    scenario = write_scenario(tmp_path, """
        [scenario]
        name = "rest"
        seeds = 1
        [protocol.train]
        iterations = 50
        [protocol.test]
        iterations = 50
        [[controllers]]
        name = "correlation"
        [[controllers]]
        name = "correlation"
        label = "still"
        params = { min_confidence = 1.0 }
        [[controllers]]
        name = "random"
        """)
    db = str(tmp_path / "r.db")
    assert main(["run", str(scenario), "--db", db]) == 0
    out = tmp_path / "board"
    assert main(["fixation", "--db", db, "--offsets", "-2:2:0.25", "--depths", "0.6,3.0",
                 "--out", str(out)]) == 0
    printed = capsys.readouterr()
    assert re.search(r"default / correlation / seed 0: [-+]0\.0\d \(10/10 rest: crossing 10;",
                     printed.out)
    # never confident enough to move: it holds still anywhere, so it has no rest
    assert "default / still / seed 0: none (0/10 rest: none 10;" in printed.out
    assert "random / seed 0: cannot probe: ValueError: the controller looks at nothing" in (
        printed.err)
    rows = list(csv.DictReader(io.StringIO((out / "rest_fixation.csv").read_text())))
    assert len(rows) == 2 * 5 * 2  # controllers x held-out textures x depths
    for row in rows:
        if row["controller"] == "still":
            assert row["rest"] == "none" and row["shares_at_rest"] == ""
            continue
        assert row["rest"] == "crossing"
        assert abs(float(row["rest_offset_deg"])) < 0.1
        assert float(row["rest_distance_m"]) == pytest.approx(float(row["depth_m"]), rel=0.05)
        assert row["rest_main_surface"] == "stimulus" == row["target_surface"]
        # its 160 x 32 px window spans 2 * 3 * 80 / 257 = 1.87 m across at 3 m: 1 m of plane
        expected = "stimulus=1.000" if row["depth_m"] == "0.6" else "stimulus=0.5"
        assert row["shares_at_rest"].startswith(expected), row
    assert (out / "rest_fixation.png").stat().st_size > 1000
    assert main(["fixation", "--db", db, "--depths", "x"]) == 2
    assert "--depths:" in capsys.readouterr().err


def test_a_run_into_a_log_prints_plain_progress_lines(tmp_path: Path) -> None:
    """With stderr redirected (CI, nohup, a file) no bars, but a line per job phase."""
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-m", "vbench", "run",
                             str(SCENARIOS / "smoke.toml"), "--db", str(tmp_path / "r.db")],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "started default / random / seed 0: train (" in result.stderr
    assert "started default / random / seed 0: test (" in result.stderr
    assert "\x1b[" not in result.stderr  # no terminal control sequences in a log
