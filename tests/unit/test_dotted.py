"""Dotted keys, TOML values on the command line, and merging."""

from __future__ import annotations

import pytest

from vbench._engine.dotted import deep_merge, flatten, parse_assignment, parse_value, set_dotted
from vbench.errors import ScenarioError


def test_values_parse_as_toml_else_strings() -> None:
    assert parse_value("5") == 5 and parse_value("0.5") == 0.5 and parse_value("true") is True
    assert parse_value("[1, 2]") == [1, 2] and parse_value('"x y"') == "x y"
    assert parse_value("folder:/tmp/a") == "folder:/tmp/a"
    assert parse_assignment(" a.b = 3 ") == ("a.b", 3)
    with pytest.raises(ScenarioError, match="expected KEY=VALUE"):
        parse_assignment("=3")


def test_set_dotted_creates_tables_and_indexes_lists() -> None:
    doc = {"controllers": [{"name": "aec"}, {"name": "random", "label": "r"}]}
    set_dotted(doc, "protocol.train.iterations", 10)
    set_dotted(doc, "controllers.r.params.x", 1)
    set_dotted(doc, "controllers.0.label", "a")
    assert doc["protocol"] == {"train": {"iterations": 10}}
    assert doc["controllers"][1]["params"] == {"x": 1}
    assert doc["controllers"][0]["label"] == "a"
    with pytest.raises(ScenarioError, match="empty segment"):
        set_dotted(doc, "a..b", 1)
    with pytest.raises(ScenarioError, match="is a value, not a table"):
        set_dotted(doc, "protocol.train.iterations.x", 1)


def test_flatten_and_merge() -> None:
    assert list(flatten({"a": {"b": [1], "c": {"d": 2}}, "e": 3})) == [
        ("a.b", [1]), ("a.c.d", 2), ("e", 3)]
    merged = deep_merge({"a": {"x": 1, "y": 2}, "l": [1, 2]}, {"a": {"y": 3}, "l": [5]})
    assert merged == {"a": {"x": 1, "y": 3}, "l": [5]}


def test_a_quoted_segment_keeps_its_dots() -> None:
    """``--set 'sweep."perturbations.0.params.angle"=[2, 6]'`` as a sweep axis."""
    doc: dict[str, object] = {}
    key, value = parse_assignment('sweep."perturbations.0.params.angle"=[2, 6]')
    set_dotted(doc, key, value)
    assert doc == {"sweep": {"perturbations.0.params.angle": [2, 6]}}
    with pytest.raises(ScenarioError, match="not a valid dotted key"):
        set_dotted(doc, 'sweep."unclosed', 1)
