"""The parameters of the ``ray`` executor (``--executor-param KEY=VALUE``)."""

from __future__ import annotations

import re

from pydantic import Field, field_validator

from vbench.api import Params

#: ``host:port`` (a hostname, an IPv4 address or a bracketed IPv6 address).
HOST_PORT = re.compile(r"^(\[[0-9a-fA-F:]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")


class RayParams(Params):
    """Where the jobs run and how a lost worker or head is handled."""

    address: str | None = Field(
        None, description="the Ray cluster to join: 'auto' (the cluster `ray start` left on "
        "this machine), 'ray://HOST:PORT' (Ray Client) or 'HOST:PORT' (its head's GCS); none: "
        "Ray's RAY_ADDRESS if set, else a local Ray with --jobs CPUs on 127.0.0.1")
    num_cpus: float = Field(1.0, gt=0.0, le=1024.0,
                            description="CPUs Ray reserves for each job (one BLAS thread runs)")
    max_retries: int = Field(1, ge=0, le=100,
                             description="reruns of a job whose worker process or node died")
    poll_s: float = Field(0.25, gt=0.0, le=10.0,
                          description="how often the driver relays progress, seconds")
    head_timeout_s: float = Field(
        10.0, gt=0.0, le=50.0, description="how long the head may go unreachable before the "
        "run stops with an error, seconds (Ray itself ends a driver after 60)")

    @field_validator("address")
    @classmethod
    def _known_form(cls, value: str | None) -> str | None:
        if value is None or value == "auto":
            return value
        rest = value.removeprefix("ray://")
        match = HOST_PORT.match(rest)
        if match is None or not 0 < int(match.group(2)) < 65536:
            raise ValueError(f"{value!r}: expected 'auto', 'ray://HOST:PORT' or 'HOST:PORT'")
        return value
