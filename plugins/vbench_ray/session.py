"""Acquiring Ray for one run, in the driver process: a local instance on 127.0.0.1, or
a cluster joined; shut down (or left) when the run ends. Ray's usage statistics are off
and its logs stay in its session folder.
"""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import ModuleType
from typing import Any

from vbench.api import THREAD_VARIABLES, ComponentError, pinned_variables
from vbench_ray.params import HOST_PORT, RayParams

PIP_HINT = "install the ray extra: pip install 'vbench[ray]'"
LOOPBACK = frozenset({"127.0.0.1", "localhost", "::1"})
#: Set for every Ray process started here: no usage statistics leave the machine.
QUIET_ENVIRONMENT = {"RAY_USAGE_STATS_ENABLED": "0"}
ONE_THREAD = {name: "1" for name in THREAD_VARIABLES}
#: What a task on a cluster's node runs with: one BLAS thread, the driver's pinned kernels.
TASK_ENVIRONMENT = {**ONE_THREAD, **pinned_variables()}


@dataclass(frozen=True)
class RaySession:
    """The Ray a run uses: the module, where it is (for messages), what to probe."""

    ray: ModuleType
    where: str
    head: tuple[str, int] | None
    #: The runtime environment of the job's tasks (None: the workers inherit it).
    runtime_env: Mapping[str, Any] | None


def import_ray() -> ModuleType:
    try:
        import ray
    except ImportError as exc:
        raise ComponentError(f"the ray executor needs Ray ({exc}); {PIP_HINT}") from None
    return ray


@contextlib.contextmanager
def acquire(params: RayParams, workers: int) -> Iterator[RaySession]:
    """Start or join Ray as ``params`` say; shut down on leaving what was started here."""
    ray = import_ray()
    address = params.address or os.environ.get("RAY_ADDRESS") or None
    if address is None:
        with _environment({**QUIET_ENVIRONMENT, **ONE_THREAD}), _loopback_kept(True):
            _init(ray, "a local Ray", address="local", num_cpus=max(1, workers),
                  include_dashboard=False, _node_ip_address="127.0.0.1")
        session = RaySession(ray, "the local Ray", _gcs(ray), None)
    else:
        target = _host_port(address)
        if target is not None:
            _reachable(address, target)
        with _environment(QUIET_ENVIRONMENT), \
                _loopback_kept(target is not None and target[0] in LOOPBACK):
            _init(ray, f"the Ray cluster at {address}", address=address)
        head = target if address.startswith("ray://") else _gcs(ray)
        session = RaySession(ray, f"the Ray cluster at {address}", head,
                             {"env_vars": TASK_ENVIRONMENT})
    try:
        yield session
    finally:
        with contextlib.suppress(Exception):
            ray.shutdown()


def _init(ray: ModuleType, what: str, **options: Any) -> None:
    try:
        ray.init(log_to_driver=False, logging_level=logging.WARNING, **options)
    except Exception as exc:  # ConnectionError, RuntimeError, ValueError, ...
        with contextlib.suppress(Exception):
            ray.shutdown()
        raise ComponentError(f"ray executor: cannot start or join {what}: "
                             f"{type(exc).__name__}: {exc}") from None


def _host_port(address: str) -> tuple[str, int] | None:
    match = HOST_PORT.match(address.removeprefix("ray://"))
    if match is None:
        return None
    return match.group(1).strip("[]"), int(match.group(2))


def _gcs(ray: ModuleType) -> tuple[str, int] | None:
    """The address of the cluster's GCS (its head), which the run watches."""
    with contextlib.suppress(Exception):
        found = _host_port(str(ray.get_runtime_context().gcs_address))
        if found is not None:
            return found
    return None


def _reachable(address: str, target: tuple[str, int]) -> None:
    """Fail at once, not after Ray's minutes of retries, if nothing listens there."""
    try:
        socket.create_connection(target, timeout=5.0).close()
    except OSError as exc:
        raise ComponentError(f"ray executor: no Ray head answers at {address} ({exc}); start "
                             f"one with `ray start --head` or check --executor-param "
                             f"address") from None


def head_answers(target: tuple[str, int], timeout_s: float = 1.0) -> bool:
    try:
        socket.create_connection(target, timeout=timeout_s).close()
    except OSError:
        return False
    return True


class HeadWatch:
    """Probes the head (a TCP connect to its GCS port): Ray's own calls to a head that is
    gone block until Ray ends the driver, so the loop asks this first."""

    def __init__(self, where: str, target: tuple[str, int] | None, timeout_s: float,
                 every_s: float = 1.0) -> None:
        self.where, self.target = where, target
        self.timeout_s, self.every_s = timeout_s, every_s
        self.last_ok = self.last_probe = time.monotonic()

    def answers(self) -> bool:
        """Whether the head answers now (True when there is nothing to probe)."""
        now = time.monotonic()
        self.last_probe = now
        if self.target is None or head_answers(self.target):
            self.last_ok = now
            return True
        return False

    def check(self, unfinished: int) -> None:
        """Raise :class:`ComponentError` once the head has not answered for ``timeout_s``."""
        if time.monotonic() - self.last_probe < self.every_s or self.answers():
            return
        if time.monotonic() - self.last_ok >= self.timeout_s:
            raise self.gone(unfinished)

    def gone(self, unfinished: int) -> ComponentError:
        silent = time.monotonic() - self.last_ok
        return ComponentError(
            f"ray executor: {self.where} stopped answering (its head node is gone?) for "
            f"{silent:.0f} s; {unfinished} job(s) did not finish. The finished jobs were "
            f"handed back; rerun on a live cluster to run the rest")


@contextlib.contextmanager
def _environment(values: Mapping[str, str]) -> Iterator[None]:
    """Set environment variables while Ray starts (its processes inherit them)."""
    saved = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


@contextlib.contextmanager
def _loopback_kept(keep: bool) -> Iterator[None]:
    """Keep 127.0.0.1 as it is while Ray starts or joins.

    Ray replaces a loopback address (its own node's, or the head's) with this machine's
    routable IP, so that other machines could join; it skips that where it believes
    clusters are off (its ``ENABLE_RAY_CLUSTER`` switch), which is what a local start,
    or a cluster that listens on 127.0.0.1 only, needs.
    """
    constants: Any = None
    if keep:
        with contextlib.suppress(ImportError):
            from ray._private import ray_constants as constants
    saved = getattr(constants, "ENABLE_RAY_CLUSTER", None)
    if saved is None:
        yield
        return
    constants.ENABLE_RAY_CLUSTER = False
    try:
        yield
    finally:
        constants.ENABLE_RAY_CLUSTER = saved
