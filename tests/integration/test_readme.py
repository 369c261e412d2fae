"""The README is the front door: its example scenario validates, CI runs its test command."""

from __future__ import annotations

import re

from support import REPO, write_scenario

from vbench._engine.scenario import load_scenario
from vbench._host.plugins import Registry

README = (REPO / "README.md").read_text(encoding="utf-8")


def test_the_readme_scenario_example_validates(tmp_path, registry: Registry) -> None:  # type: ignore[no-untyped-def]
    (example,) = [block for block in re.findall(r"```toml\n(.*?)```", README, re.S)
                  if "[scenario]" in block]
    scenario = load_scenario(write_scenario(tmp_path, example), registry)
    assert [c.id for c in scenario.conditions] == ["angle=2", "angle=6", "angle=16"]


def test_ci_runs_the_readme_commands() -> None:
    commands = re.findall(r"```sh\n(.*?)```", README, re.S)
    install, test = commands[0].strip(), commands[1].strip()
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    assert "pip install -e '.[test]'" in install and "vbench run scenarios/control.toml" in install
    assert test in ci
