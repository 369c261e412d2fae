"""``vbench run FILE``: run (or resume) a scenario and store its results."""

from __future__ import annotations

import sqlite3

import click
from rich.console import Console

from vbench.commands.options import db_option, set_option
from vbench.dotted import parse_assignment
from vbench.errors import Interrupted, RunFailed, StorageError
from vbench.plugins import default_registry
from vbench.results import ResultStore
from vbench.runner import ExecutorChoice, make_executor, run_scenario
from vbench.scenario import load_scenario


@click.command()
@click.argument("scenario_file", type=click.Path(dir_okay=False))
@set_option
@click.option("--jobs", "-j", "workers", type=click.IntRange(min=1), default=1,
              show_default=True, help="Worker processes (more than 1: a local process pool).")
@click.option("--executor", default=None,
              help="Executor plugin by name (default: serial for --jobs 1, else process).")
@click.option("--executor-param", "executor_params", multiple=True, metavar="KEY=VALUE",
              help="A parameter of the executor (repeatable; VALUE is TOML, else a string).")
@db_option
@click.option("--progress/--no-progress", default=True, help="Show progress bars.")
def run(scenario_file: str, overrides: tuple[str, ...], workers: int, executor: str | None,
        executor_params: tuple[str, ...], db: str, progress: bool) -> int:
    """Run SCENARIO_FILE: every condition x controller x seed; finished jobs are skipped."""
    registry = default_registry()
    scenario = load_scenario(scenario_file, registry, overrides)
    name = executor or ("serial" if workers == 1 else "process")
    spec = registry.get("executor", name)
    raw = dict(parse_assignment(text, "--executor-param") for text in executor_params)
    # a bad executor fails before anything is written
    runner = make_executor(registry, ExecutorChoice(name, spec.parse(raw, "--executor-param"),
                                                    workers))
    console = Console(stderr=True, soft_wrap=True)
    try:
        with ResultStore(db) as store:
            summary = run_scenario(scenario, store, registry, executor=runner,
                                   console=console, show_progress=progress)
    except KeyboardInterrupt:
        raise Interrupted("finished jobs are stored; run the same command again to "
                          "resume") from None
    except sqlite3.DatabaseError as exc:  # damaged under us, e.g. truncated
        raise StorageError(f"{db}: the results database cannot be read or written ({exc}); "
                           f"move it aside to start afresh (the artifacts folder beside it "
                           f"keeps the finished runs' files)") from None
    elsewhere = (f", {summary.elsewhere} run by another process at the same time"
                 if summary.elsewhere else "")
    console.print(f"{summary.finished} finished, {summary.failed} failed, "
                  f"{summary.skipped} skipped (already finished){elsewhere}; results in {db}")
    if not summary.ok:
        raise RunFailed(f"{summary.failed} job(s) failed; see `vbench results --db {db} "
                        f"--status failed`; rerun to retry them")
    return 0
