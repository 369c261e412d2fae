"""The ``ray`` executor: runs a scenario's jobs as Ray tasks, locally or on a cluster.

``vbench run FILE --executor ray --jobs N`` starts a local Ray with N CPUs on
127.0.0.1; ``--executor-param address=HOST:PORT`` (or ``auto``, ``ray://HOST:PORT``, or
RAY_ADDRESS) joins a cluster whose nodes have vbench and the same plugins installed.
The results store stays with the driver. Install with ``pip install 'vbench[ray]'``;
Ray is imported only when a run starts, so the plugin registers without it. See
docs/ray.md.
"""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import ExecutorRegistrar
from vbench_ray.executor import RayExecutor
from vbench_ray.params import RayParams

__all__ = ["RayExecutor", "RayParams"]


@hookimpl
def vbench_register_executors(register: ExecutorRegistrar) -> None:
    register("ray", RayExecutor, params=RayParams,
             description="one Ray task per job: a local Ray (--jobs N CPUs) or a cluster "
                         "(address=HOST:PORT)")
