"""Child processes of a simulated robot: logged to files, stopped with it, never orphaned."""

from __future__ import annotations

import contextlib
import ctypes
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import FrameType, TracebackType
from typing import Any

PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:  # runs in the child between fork and exec
    libc = ctypes.CDLL(None)
    libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


class Child:
    """A process started by a simulator; its output goes to ``log``."""

    def __init__(self, name: str, argv: Sequence[str], env: Mapping[str, str],
                 log: Path) -> None:
        self.name, self.log = name, log
        with open(log, "w") as out:
            self.process = subprocess.Popen(list(argv), env=dict(env), stdin=subprocess.DEVNULL,
                                            stdout=out, stderr=subprocess.STDOUT,
                                            preexec_fn=_die_with_parent)
        self.pid = self.process.pid
        self.reported = False

    def exited(self) -> int | None:
        return self.process.poll()

    def tail(self, lines: int = 15) -> str:
        text = self.log.read_text(errors="replace") if self.log.is_file() else ""
        return "\n".join(text.splitlines()[-lines:])

    def stop(self, timeout_s: float = 5.0) -> None:
        """SIGTERM, then SIGKILL after ``timeout_s``."""
        for sig in (signal.SIGTERM, signal.SIGKILL):
            if self.process.poll() is not None:
                return
            with contextlib.suppress(ProcessLookupError):
                self.process.send_signal(sig)
            with contextlib.suppress(subprocess.TimeoutExpired):
                self.process.wait(timeout_s)


def wait_until(ready: Callable[[], bool], child: Child, what: str, timeout_s: float) -> None:
    """Poll ``ready`` until true; RuntimeError if ``child`` exits or time runs out."""
    deadline = time.monotonic() + timeout_s
    while not ready():
        code = child.exited()
        if code is not None:
            raise RuntimeError(f"{child.name} exited with code {code} before {what}; "
                               f"the end of {child.log}:\n{child.tail()}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"{child.name}: no {what} after {timeout_s:.0f} s; the end of "
                               f"{child.log}:\n{child.tail()}")
        time.sleep(0.05)


def watch(children: list[Child], stop: threading.Event, say: Callable[[str], None]) -> int:
    """Wait for a signal; report (once) a child that exits meanwhile. 0 if none did."""
    failed = False
    while not stop.wait(0.2):
        for child in children:
            code = child.exited()
            if code is not None and not child.reported:
                child.reported = failed = True
                say(f"{child.name} (pid {child.pid}) exited with code {code}; the end of "
                    f"{child.log}:\n{child.tail()}")
    say("stopping")
    return 1 if failed else 0


class Supervisor:
    """A sim's children under one stop: SIGINT and SIGTERM set :attr:`stop`.

    Leaving the ``with`` block stops the children (the last started first) and restores
    the signal handlers; the logs (in :attr:`logs`) go when :meth:`watch` saw nothing go
    wrong, and are kept (and named) otherwise.
    """

    def __init__(self, prefix: str) -> None:
        self.logs = Path(tempfile.mkdtemp(prefix=prefix))
        self.children: list[Child] = []
        self.stop = threading.Event()
        self.code: int | None = None
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> Supervisor:
        def on_signal(signum: int, frame: FrameType | None) -> None:
            self.stop.set()

        self._previous = {sig: signal.signal(sig, on_signal)
                          for sig in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        for child in reversed(self.children):
            child.stop()
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        if error is None and self.code == 0:
            shutil.rmtree(self.logs, ignore_errors=True)

    def watch(self, say: Callable[[str], None]) -> int:
        """:func:`watch` the children until a signal: 0 if none exited meanwhile."""
        self.code = watch(self.children, self.stop, say)
        return self.code
