"""Shipped scenarios by name: found from any folder, a path wins, suites resolve members
by name, `vbench scenarios` lists them, `copy` starts your own; names that would become
paths out of the results folder are refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from support import SCENARIOS

from vbench._cli.cli import main
from vbench._cli.commands.scenarios_command import _print
from vbench._engine.scenario import load_scenario
from vbench._engine.suite import scenario_files
from vbench._host.plugins import Registry
from vbench._shipping import catalog
from vbench._shipping.catalog_summary import ShippedScenario
from vbench._shipping.estimates import reference_rates
from vbench.errors import ScenarioError


def test_every_scenario_of_the_repository_ships() -> None:
    assert catalog.shipped_names() == sorted(p.stem for p in SCENARIOS.glob("*.toml"))
    assert catalog.shipped_folder().resolve() == SCENARIOS.resolve()


def test_a_name_finds_the_shipped_file_from_any_folder(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    for argument in ("tilt_sweep", "tilt_sweep.toml"):
        found = catalog.locate(argument)
        assert found.shipped and found.path.name == "tilt_sweep.toml"
        assert found.note and "the shipped scenario 'tilt_sweep'" in found.note


def test_a_file_wins_over_a_shipped_name_and_says_so(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    Path("smoke.toml").write_text("[[controllers]]\nname = 'random'\n")
    found = catalog.locate("smoke.toml")
    assert not found.shipped and found.path == Path("smoke.toml")
    assert found.note and "not the shipped scenario 'smoke'" in found.note
    assert catalog.locate("./smoke.toml").note is None  # a path: no name involved


def test_an_unknown_name_suggests_a_shipped_one(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioError, match="no shipped scenario of that name; did you mean "
                                            "'tilt_sweep'"):
        catalog.locate("tilt_swep")
    assert main(["validate", "nonesuch"]) == 2


def test_a_suite_of_your_own_lists_shipped_scenarios_by_name(tmp_path: Path) -> None:
    suite = tmp_path / "mine.toml"
    suite.write_text('[suite]\nscenarios = ["smoke", "local"]\n')
    (tmp_path / "local.toml").write_text("[[controllers]]\nname = 'random'\n")
    assert [p.resolve() for p in scenario_files([suite])] == [
        (SCENARIOS / "smoke.toml").resolve(), (tmp_path / "local.toml").resolve()]
    shipped = {path.stem for path in scenario_files(["paper"])}
    assert {"control", "adaptation", "classic_pan"} <= shipped


def test_scenarios_lists_jobs_and_cost(capsys: pytest.CaptureFixture[str],
                                       tmp_path: Path) -> None:
    assert main(["scenarios", "--json", "--db", str(tmp_path / "none.db")]) == 0
    listed = {item["name"]: item for item in json.loads(capsys.readouterr().out)["scenarios"]}
    assert listed["smoke"]["jobs"] == 1 and listed["smoke"]["kind"] == "scenario"
    assert listed["tilt_sweep"]["jobs"] == 40 and listed["tilt_sweep"]["core_hours"] > 0.5
    assert listed["paper"]["kind"] == "suite" and listed["paper"]["jobs"] == 610
    assert listed["control"]["description"].startswith("AEC, no perturbation")


def test_a_problem_naming_a_path_is_printed_as_it_is(capsys: pytest.CaptureFixture[str]) -> None:
    # a suite naming a scenario file that is gone: the message holds "[/path: ...]", which
    # rich would read as a closing tag
    broken = ShippedScenario("mine", "suite", "my suite", "/x/mine.toml", None, None,
                             "/x/gone.toml: scenario file not found")
    _print([broken], reference_rates())
    assert "[/x/gone.toml: scenario file not found]" in capsys.readouterr().out


def test_copy_starts_your_own(tmp_path: Path, registry: Registry,
                              capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios", "copy", "smoke", str(tmp_path / "mine")]) == 0
    copied = tmp_path / "mine" / "smoke.toml"
    assert copied.read_text() == (SCENARIOS / "smoke.toml").read_text()
    assert load_scenario(copied, registry).name == "smoke"
    assert main(["scenarios", "copy", "smoke", str(tmp_path / "mine")]) == 2
    assert "already exists" in capsys.readouterr().err


def test_names_that_would_leave_the_results_folder_are_refused(tmp_path: Path,
                                                               registry: Registry) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[scenario]\nname = "../up"\n[[controllers]]\nname = "random"\n'
                   'label = "/abs"\n')
    with pytest.raises(ScenarioError) as caught:
        load_scenario(bad, registry)
    assert "scenario.name: '../up' climbs out of its folder" in str(caught.value)
    assert "controllers.0.label: '/abs' is an absolute path" in str(caught.value)
    dots = tmp_path / "...toml"
    dots.write_text("[[controllers]]\nname = 'random'\n")
    assert load_scenario(dots, registry).name == "scenario"
