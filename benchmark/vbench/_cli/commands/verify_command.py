"""``vbench verify``: re-run a sample of a record's seeds and compare every metric."""

from __future__ import annotations

import click

from vbench._engine.scenario_run import git_revision
from vbench._host.plugins import default_registry
from vbench._shipping.submission import read_submission, write_submission
from vbench._shipping.submit import who
from vbench._shipping.verify import stamp, verify
from vbench.errors import RunFailed
from vbench.numerics import numerics_label


@click.command("verify")
@click.argument("record_file", type=click.Path(dir_okay=False))
@click.option("--seeds", "seeds", type=click.IntRange(min=1), default=1, show_default=True,
              help="How many of the record's seeds to re-run (drawn from its digest).")
@click.option("--jobs", "-j", "workers", type=click.IntRange(min=1), default=1,
              show_default=True, help="Worker processes.")
@click.option("--by", "by", default=None, help="Who verifies (default: user@host).")
@click.option("--stamp/--no-stamp", "write_stamp", default=True,
              help="Add the verification to the record file when it matches.")
@click.option("--trust-code", is_flag=True,
              help="Re-run runs whose model loads with trust_code = true (it unpickles the "
                   "submitter's file: runs its code).")
def verify_record(record_file: str, seeds: int, workers: int, by: str | None,
                  write_stamp: bool, trust_code: bool) -> int:
    """Re-run seeds of RECORD_FILE and compare every stored metric bit for bit.

    Exit 0: verified; 1: a metric differs (each diff is printed); 2: not a record, or a
    plugin or version it needs is not installed."""
    record = read_submission(record_file)
    here = git_revision()
    if record.vbench.git_revision and here and here != record.vbench.git_revision:
        click.echo(f"note: the record was made at revision {record.vbench.git_revision}, this "
                   f"vbench is at {here}", err=True)
    if numerics_label() != record.provenance.numerics:
        click.echo(f"note: the record's kernels were '{record.provenance.numerics}', this "
                   f"machine's are '{numerics_label()}': the bits may differ for that alone "
                   f"(docs/reproduction.md, machines and reruns)", err=True)
    outcome = verify(record, default_registry(), seeds, workers, trust_code)
    for line in outcome.failures:
        click.echo(f"failed: {line}", err=True)
    for diff in outcome.diffs:
        click.echo(f"mismatch: {diff.line()}", err=True)
    scope = (f"seed(s) {', '.join(map(str, outcome.seeds))} of {len(record.seed_indices())}: "
             f"{outcome.runs} run(s)")
    if not outcome.verified:
        raise RunFailed(f"{record_file}: NOT verified: {len(outcome.diffs)} metric(s) differ"
                        + (f", {len(outcome.failures)} failure(s)" if outcome.failures else "")
                        + f" ({scope})")
    if write_stamp:
        write_submission(stamp(record, outcome, by or who()), record_file)
    click.echo(f"{record_file}: verified: {scope}, every metric bit for bit"
               + (" (stamped into the record)" if write_stamp else ""))
    return 0
