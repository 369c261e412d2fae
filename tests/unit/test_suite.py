"""Several scenarios in one command: suite files, their order, and start files that an
earlier scenario of the same command will store."""

from __future__ import annotations

from pathlib import Path

import pytest
from support import SCENARIOS, write_scenario

from vbench._engine.suite import plan, scenario_files
from vbench._host.plugins import Registry
from vbench.errors import ScenarioError

FIRST = """
[scenario]
name = "first"
[protocol.train]
iterations = 200
[protocol.test]
iterations = 100
[[controllers]]
name = "aec"
"""

SECOND = """
[scenario]
name = "second"
seeds = 2
[protocol.train]
enabled = false
[protocol.test]
iterations = 100
[[controllers]]
name = "aec"
params = { init_state = "results/artifacts/first/default/aec/seed{seed}/controller_state" }
"""


def test_a_suite_lists_files_in_order_once_each(tmp_path: Path) -> None:
    first = write_scenario(tmp_path, FIRST, "first.toml")
    second = write_scenario(tmp_path, SECOND, "second.toml")
    inner = write_scenario(tmp_path, '[suite]\nscenarios = ["first.toml"]\n', "inner.toml")
    outer = write_scenario(tmp_path, '[suite]\nscenarios = ["inner.toml", "second.toml", '
                                     '"first.toml"]\n', "outer.toml")
    assert scenario_files([outer]) == [first, second]
    assert scenario_files([second, inner]) == [second, first]
    loop = write_scenario(tmp_path, '[suite]\nscenarios = ["loop.toml"]\n', "loop.toml")
    with pytest.raises(ScenarioError, match="includes itself"):
        scenario_files([loop])
    bad = write_scenario(tmp_path, "[suite]\nscenario = []\n", "bad.toml")
    with pytest.raises(ScenarioError, match=r"bad\.toml: suite.scenario: unknown key"):
        scenario_files([bad])


def test_a_start_file_an_earlier_scenario_stores_may_be_missing_yet(
        tmp_path: Path, registry: Registry, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    first = write_scenario(tmp_path, FIRST, "first.toml")
    second = write_scenario(tmp_path, SECOND, "second.toml")
    artifacts = Path("results/artifacts")
    planned = plan([first, second], registry, (), artifacts)
    assert [(p.scenario.name, p.deferred) for p in planned] == [("first", False),
                                                                 ("second", True)]
    with pytest.raises(ScenarioError, match="init_state: no such file"):
        plan([second, first], registry, (), artifacts)  # the producer comes too late
    with pytest.raises(ScenarioError, match="init_state: no such file"):
        plan([first, second], registry, (), Path("elsewhere/artifacts"))  # not stored there


#: Published scenarios the suites cannot run by themselves: ppo scores a model that
#: examples/ppo_vergence.py trains first (through Gymnasium, outside vbench's runner).
OUTSIDE_THE_SUITE = {"ppo"}


def test_the_two_suites_name_every_published_scenario(registry: Registry) -> None:
    # and the sensitivity study, a suite of its own (490 jobs of 100,000 iterations)
    names = {path.stem for path in scenario_files([SCENARIOS / "paper.toml",
                                                   SCENARIOS / "beyond.toml",
                                                   SCENARIOS / "aec_sensitivity_study.toml"])}
    published = {path.stem for path in (SCENARIOS.parent / "leaderboard").glob("*.csv")
                 if not path.stem.endswith(("_landscape", "_fixation"))}
    assert published - OUTSIDE_THE_SUITE <= names
