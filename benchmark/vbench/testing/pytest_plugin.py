"""pytest plugin of the kit: ``pytest --vbench-plugin NAME`` checks every component that the
installed vbench plugin NAME registers (one test per component), beside the other tests.

Registered as a ``pytest11`` entry point, so it is there wherever vbench is installed.
"""

from __future__ import annotations

from pathlib import Path

import pytest

CONFORMANCE_MODULE = Path(__file__).with_name("conformance_tests.py")


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("vbench")
    group.addoption("--vbench-plugin", action="append", default=[], metavar="NAME",
                    help="run vbench's conformance checks on every component the installed "
                         "vbench plugin NAME registers (repeatable)")


def pytest_configure(config: pytest.Config) -> None:
    if config.getoption("vbench_plugin") and str(CONFORMANCE_MODULE) not in config.args:
        config.args.append(str(CONFORMANCE_MODULE))
