"""Collected by ``pytest --vbench-plugin NAME``: one conformance test per component."""

from __future__ import annotations

import pytest

from vbench._host.plugins import ComponentSpec, default_registry
from vbench.testing.checks import check_component


def pytest_generate_tests(metafunc: pytest.Metafunc) -> None:
    if "vbench_component" not in metafunc.fixturenames:
        return
    registry = default_registry()
    specs: list[ComponentSpec] = []
    for plugin in metafunc.config.getoption("vbench_plugin"):
        specs += registry.of_plugin(plugin)
    metafunc.parametrize("vbench_component", specs,
                         ids=[f"{spec.plugin}:{spec.kind}:{spec.name}" for spec in specs])


def test_conforms(vbench_component: ComponentSpec) -> None:
    check_component(vbench_component)
