"""Metric names are spelled once, in vbench._engine.metrics_catalog; the rest of the core names
them through it."""

from __future__ import annotations

import ast
from pathlib import Path

from vbench._engine import metrics_catalog as catalog

CORE = Path(__file__).parents[2] / "benchmark" / "vbench"
NAMES = {metric.name for metric in catalog.EVERY_METRIC} | {
    metric(phase).name for metric in (catalog.clipped_actions, catalog.actions_beyond_range)
    for phase in ("train", "test")}
#: Pieces of f-strings that would spell a family of names again.
FRAGMENTS = ("ame_", "_clipped_actions", "_actions_beyond_range", catalog.LEARNED.prefix)


def bare_names(path: Path) -> list[str]:
    """Where a module spells a metric's name (or a family's fragment) as a literal."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr):
            found += [f"{path.name}:{node.lineno}: f-string {part.value!r}"
                      for part in node.values if isinstance(part, ast.Constant)
                      and isinstance(part.value, str) and part.value in FRAGMENTS]
        elif isinstance(node, ast.Constant) and node.value in NAMES | {catalog.LEARNED.prefix}:
            found.append(f"{path.name}:{node.lineno}: {node.value!r}")
    return found


def test_the_core_spells_no_metric_name_outside_the_catalog() -> None:
    modules = [path for path in CORE.rglob("*.py") if path.name != "metrics_catalog.py"]
    assert len(modules) > 30
    assert [line for path in modules for line in bare_names(path)] == []


def test_the_grep_finds_a_bare_name(tmp_path: Path) -> None:
    module = tmp_path / "bad.py"
    module.write_text('x = {"ame_final": 1}\ny = f"ame_{10}k"\n', encoding="utf-8")
    assert len(bare_names(module)) == 2


def test_every_metric_is_described_once() -> None:
    names = [metric.name for metric in catalog.EVERY_METRIC]
    assert len(names) == len(set(names))
    assert all(metric.description and metric.series for metric in catalog.EVERY_METRIC)
    assert set(catalog.names(catalog.LEADERBOARD)) <= set(names)
    assert catalog.names(catalog.RESULTS_TABLE) == (
        "ame_final", "tail_mean", "tail_median", "test_median", "test_q1", "test_q3")
    assert catalog.LEARNED.name("rate") == "learned/rate"
