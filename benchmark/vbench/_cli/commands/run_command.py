"""``vbench run FILE...``: run (or resume) scenarios and store their results."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import click
from rich.console import Console

from vbench._cli.commands.options import announce_located, db_option, set_option
from vbench._engine.dotted import parse_assignment
from vbench._engine.job_selection import JobSelection
from vbench._engine.results import ResultStore
from vbench._engine.scenario_run import ExecutorChoice, RunSummary, make_executor, run_scenarios
from vbench._engine.suite import batches, plan, ready
from vbench._engine.suite import scenario_files as expand_files
from vbench._host.plugins import default_registry
from vbench.errors import Interrupted, RunFailed, StorageError


@click.command()
@click.argument("scenario_files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@set_option
@click.option("--jobs", "-j", "workers", type=click.IntRange(min=1), default=1,
              show_default=True, help="Worker processes (more than 1: a local process pool).")
@click.option("--executor", default=None,
              help="Executor plugin by name (default: serial for --jobs 1, else process).")
@click.option("--executor-param", "executor_params", multiple=True, metavar="KEY=VALUE",
              help="A parameter of the executor (repeatable; VALUE is TOML, else a string).")
@click.option("--condition", "conditions", multiple=True, metavar="ID",
              help="Run only this condition (repeatable): a study in parts.")
@click.option("--controller", "controllers", multiple=True, metavar="LABEL",
              help="Run only this controller label (repeatable).")
@db_option
@click.option("--progress/--no-progress", default=True, help="Show progress.")
def run(scenario_files: tuple[str, ...], overrides: tuple[str, ...], workers: int,
        executor: str | None, executor_params: tuple[str, ...],
        conditions: tuple[str, ...], controllers: tuple[str, ...], db: str,
        progress: bool) -> int:
    """Run SCENARIO_FILES (scenario or suite files, or shipped scenarios by name: `vbench
    scenarios` lists them), one after another: every condition x controller x seed, or
    those --condition and --controller pick (they keep their keys, so the parts add up to
    the whole); finished jobs are skipped. --set applies to every file."""
    registry = default_registry()
    announce_located(scenario_files)
    files = expand_files(scenario_files)
    planned = plan(files, registry, overrides, Path(db).parent / "artifacts")
    selection = JobSelection(frozenset(conditions), frozenset(controllers))
    selection.check_against([item.scenario for item in planned])
    name = executor or ("serial" if workers == 1 else "process")
    spec = registry.get("executor", name)
    raw = dict(parse_assignment(text, "--executor-param") for text in executor_params)
    # a bad executor fails before anything is written
    runner = make_executor(registry, ExecutorChoice(name, spec.parse(raw, "--executor-param"),
                                                    workers))
    console = Console(stderr=True, soft_wrap=True)
    summaries: list[RunSummary] = []
    try:
        with ResultStore(db) as store:
            for batch in batches(planned):  # a scenario that waits for files starts one
                summaries.append(run_scenarios([ready(item, registry, overrides)
                                                for item in batch], store, registry,
                                               executor=runner, console=console,
                                               show_progress=progress,
                                               selection=selection))
    except KeyboardInterrupt:
        raise Interrupted("finished jobs are stored; run the same command again to "
                          "resume") from None
    except sqlite3.DatabaseError as exc:  # damaged under us, e.g. truncated
        raise StorageError(f"{db}: the results database cannot be read or written ({exc}); "
                           f"move it aside to start afresh (the artifacts folder beside it "
                           f"keeps the finished runs' files)") from None
    total = RunSummary(sum(s.total for s in summaries), sum(s.skipped for s in summaries),
                       sum(s.finished for s in summaries), sum(s.failed for s in summaries),
                       sum(s.elsewhere for s in summaries))
    elsewhere = (f", {total.elsewhere} run by another process at the same time"
                 if total.elsewhere else "")
    scope = f" in {len(planned)} scenarios" if len(planned) > 1 else ""
    console.print(f"{total.finished} finished, {total.failed} failed, "
                  f"{total.skipped} skipped (already finished){elsewhere}{scope}; results in "
                  f"{db}")
    if not total.ok:
        raise RunFailed(f"{total.failed} job(s) failed; see `vbench results --db {db} "
                        f"--status failed`; rerun to retry them")
    return 0
