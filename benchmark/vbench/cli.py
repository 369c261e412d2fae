"""The ``vbench`` command line: run, validate, plugins, results (and plugins' commands).

Exit codes: 0 success, 1 a run with failed jobs, 2 invalid input, 130 interrupted.
User errors print one message, never a Python traceback.
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Sequence

import click

from vbench import __version__
from vbench.commands import (
    landscape_command,
    leaderboard_command,
    new_plugin_command,
    plugins_command,
    results_command,
    run_command,
    scenarios_command,
    submit_command,
    validate_command,
    verify_command,
)
from vbench.errors import Interrupted, VbenchError
from vbench.plugins import add_commands, default_registry

INTERRUPTED = 130


def build_cli() -> click.Group:
    @click.group(context_settings={"help_option_names": ["-h", "--help"]})
    @click.version_option(__version__, prog_name="vbench")
    def cli() -> None:
        """vbench: benchmark vergence controllers on simulated and real binocular heads."""

    for command in (run_command.run, validate_command.validate, plugins_command.plugins,
                    results_command.results, leaderboard_command.leaderboard,
                    landscape_command.landscape, new_plugin_command.new_plugin,
                    scenarios_command.scenarios, submit_command.submit,
                    verify_command.verify_record):
        cli.add_command(command)
    add_commands(default_registry(), cli)
    return cli


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt  # SIGTERM stops a run as Ctrl-C does: finished jobs are kept


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``vbench`` script; returns the exit code."""
    try:
        result = build_cli().main(args=list(argv) if argv is not None else None,
                                  prog_name="vbench", standalone_mode=False)
    except (click.exceptions.Abort, KeyboardInterrupt) as exc:
        cause = exc if isinstance(exc, Interrupted) else exc.__cause__  # click wraps it
        hint = cause.hint if isinstance(cause, Interrupted) else ""
        click.echo("interrupted" + (f": {hint}" if hint else ""), err=True)
        return INTERRUPTED
    except click.ClickException as exc:
        exc.show()
        return exc.exit_code
    except click.exceptions.Exit as exc:
        return int(exc.exit_code)
    except VbenchError as exc:
        click.echo(f"error: {exc}", err=True)
        return exc.exit_code
    except OSError as exc:
        click.echo(f"error: {exc}", err=True)
        return 1
    return int(result) if isinstance(result, int) else 0


def entry() -> None:
    """The console script: SIGTERM stops a run as Ctrl-C does."""
    signal.signal(signal.SIGTERM, _terminate)
    sys.exit(main())
