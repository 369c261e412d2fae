"""Classical vergence baselines and the random policy."""

from __future__ import annotations

from vbench import hookimpl
from vbench_classic.random_policy import RandomPolicy

__all__ = ["RandomPolicy"]


@hookimpl
def vbench_register_controllers(register):  # type: ignore[no-untyped-def]
    register("random", RandomPolicy.from_params, params=RandomPolicy.Params,
             description="uniform over the 11 actions: the paper's reference (~7.5 deg AME)")
