"""One vbench job at a time drives a head: a lock file per domain and command topic.

Held (``flock``) while a backend is open; a second backend on the same head, e.g.
another worker of ``vbench run --jobs 2``, is refused at once instead of mixing its
commands in.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import tempfile
from pathlib import Path
from typing import IO

from vbench.api import ComponentError


class HeadLock:
    """An exclusive, non-blocking lock named after the head."""

    def __init__(self, domain_id: int, command_topic: str) -> None:
        digest = hashlib.sha1(command_topic.encode()).hexdigest()[:10]
        self.path = Path(tempfile.gettempdir()) / f"vbench-ros2-d{domain_id}-{digest}.lock"
        self._file: IO[str] | None = open(self.path, "a")  # noqa: SIM115 - held until close
        try:
            fcntl.flock(self._file.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._file.close()
            self._file = None
            raise ComponentError(f"another vbench job drives the head of {command_topic} on "
                                 f"ROS domain {domain_id} (lock {self.path}): run the robot "
                                 f"with --jobs 1") from None
        self._file.write(f"{os.getpid()}\n")
        self._file.flush()

    def release(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
