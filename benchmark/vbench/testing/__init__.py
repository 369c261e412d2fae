"""The conformance kit: checks any plugin author runs against their own components.

::

    from vbench.testing import check_controller

    def test_my_controller_conforms():
        check_controller("hold")            # by registered name, from the installed plugins

Each ``check_*`` builds the component (twice, from one seed) and exercises its contract
(:mod:`vbench.api`); it returns a :class:`CheckReport` of the checks that ran, or raises
a :class:`ConformanceError` naming the component, the check and what was seen. A
component is given by registered name, by a :class:`~vbench._host.plugins.ComponentSpec`, or
built in place with :func:`component` (to check one before registering it). Required
parameters without a default take their ``examples`` value; ``params=`` overrides.

``pytest --vbench-plugin NAME`` runs every check on every component plugin NAME
registers (the pytest plugin :mod:`vbench.testing.pytest_plugin`).
"""

from vbench.testing.checks import (
    CheckReport,
    ConformanceError,
    check_backend,
    check_component,
    check_controller,
    check_executor,
    check_perturbation,
    check_texture_set,
    component,
)
from vbench.testing.helpers import Viewer, noise_texture, shifted_pair

__all__ = [
    "CheckReport",
    "ConformanceError",
    "Viewer",
    "check_backend",
    "check_component",
    "check_controller",
    "check_executor",
    "check_perturbation",
    "check_texture_set",
    "component",
    "noise_texture",
    "shifted_pair",
]
