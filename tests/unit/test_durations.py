"""What runs cost: grouping stored durations and bounding the wall clock."""

from __future__ import annotations

import pytest

from vbench._engine.durations import Cost, costs, wall_clock_bound_s
from vbench._engine.results import RunRow


def run(scenario: str, controller: str, duration_s: float | None,
        status: str = "finished") -> RunRow:
    return RunRow(0, f"{scenario}-{controller}-{duration_s}", scenario, "default", controller,
                  "planar", 0, status, {}, {}, {}, {}, None, None, duration_s, None)


def test_costs_group_finished_runs_by_scenario_and_controller() -> None:
    items = costs([run("b", "aec", 100.0), run("b", "aec", 120.0), run("b", "aec", 2000.0),
                   run("a", "zdf", 10.0), run("a", "zdf", 5.0, status="failed"),
                   run("a", "zdf", None)])
    assert items == [Cost("a", "zdf", 1, 10.0, 10.0, 10.0),
                     Cost("b", "aec", 3, 120.0, 2220.0, 2000.0)]
    assert items[1].typical_s == 360.0


def test_the_wall_clock_bound_is_the_share_per_cpu_or_the_longest_run() -> None:
    items = [Cost("a", "aec", 4, 100.0, 400.0, 100.0), Cost("a", "zdf", 2, 50.0, 100.0, 60.0)]
    assert wall_clock_bound_s(items, 2) == 250.0
    assert wall_clock_bound_s(items, 100) == 100.0
    assert wall_clock_bound_s([], 4) == 0.0
    with pytest.raises(ValueError, match="at least 1"):
        wall_clock_bound_s(items, 0)
