"""The exceptions vbench shows to users (no traceback) and their exit codes."""

from __future__ import annotations


class VbenchError(Exception):
    """An error in the user's input or environment: shown as one message, exit code 2."""

    exit_code = 2


class ScenarioError(VbenchError):
    """A scenario file that cannot be read or does not validate."""


class ComponentError(VbenchError):
    """A plugin component that is unknown, unavailable, or rejects its parameters."""


class RunFailed(VbenchError):
    """A run in which at least one job failed (exit code 1)."""

    exit_code = 1


class StorageError(VbenchError):
    """The results store could not take a result (disk full, file damaged): exit code 1."""

    exit_code = 1


class Interrupted(KeyboardInterrupt):
    """Ctrl-C or SIGTERM, with what the interrupted command wants the user to know."""

    def __init__(self, hint: str) -> None:
        super().__init__(hint)
        self.hint = hint
