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
from vbench._cli.commands.lazy import LazyCommand, LazyGroup
from vbench._host.plugins import add_commands, default_registry
from vbench.errors import Interrupted, VbenchError

INTERRUPTED = 130

#: The core's commands, imported only when run (``vbench --help`` imports none of them).
COMMANDS = {
    "run": LazyCommand("vbench._cli.commands.run_command:run",
                       "Run scenarios or suites, by file or shipped name; resumes."),
    "validate": LazyCommand("vbench._cli.commands.validate_command:validate",
                            "Check scenario files without running them; list their jobs."),
    "plugins": LazyCommand("vbench._cli.commands.plugins_command:plugins",
                           "Installed plugins, what each registers, and failures."),
    "results": LazyCommand("vbench._cli.commands.results_command:results",
                           "One row per stored run, one run in full, or their cost."),
    "leaderboard": LazyCommand("vbench._cli.commands.leaderboard_command:leaderboard",
                               "Tables over seeds (95% CIs), figures and the site."),
    "landscape": LazyCommand("vbench._cli.commands.landscape_command:landscape",
                             "What stored controllers make of frames at known offsets."),
    "fixation": LazyCommand("vbench._cli.commands.fixation_command:fixation",
                            "Where stored controllers rest per stimulus; what they see."),
    "new-plugin": LazyCommand("vbench._cli.commands.new_plugin_command:new_plugin",
                              "Write a pip-installable plugin skeleton with its test."),
    "scenarios": LazyCommand("vbench._cli.commands.scenarios_command:scenarios",
                             "The shipped scenarios (jobs, core-hours); copy one to start."),
    "submit": LazyCommand("vbench._cli.commands.submit_command:submit",
                          "Write a scenario's runs as a record anyone can verify."),
    "verify": LazyCommand("vbench._cli.commands.verify_command:verify_record",
                          "Re-run a record's seeds and compare every metric bit for bit."),
}


def build_cli() -> click.Group:
    @click.group(cls=LazyGroup, lazy=COMMANDS,
                 context_settings={"help_option_names": ["-h", "--help"]})
    @click.version_option(__version__, prog_name="vbench")
    def cli() -> None:
        """vbench: benchmark vergence controllers on simulated and real binocular heads."""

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
