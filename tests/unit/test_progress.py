"""Progress without a terminal: a line per job phase, a status line at most every 30 s."""

from __future__ import annotations

import io

from rich.console import Console

from vbench._engine.progress import STATUS_EVERY_S, BarView, LineView, ProgressView, progress_view


def test_lines_per_phase_and_a_status_every_30_seconds() -> None:
    out = io.StringIO()
    now = [0.0]
    view = LineView(Console(file=out, width=300), 2, {"a": "c / aec / seed 0",
                                                       "b": "c / aec / seed 1"},
                    clock=lambda: now[0])
    view.update("a", "train", 0, 100)
    view.update("a", "train", 50, 100)
    now[0] = STATUS_EVERY_S - 1
    view.update("a", "train", 60, 100)
    assert out.getvalue().splitlines() == ["started c / aec / seed 0: train (100 iterations)"]
    now[0] = STATUS_EVERY_S + 1
    view.update("b", "train", 10, 100)
    lines = out.getvalue().splitlines()
    assert lines[1] == "started c / aec / seed 1: train (100 iterations)"
    assert lines[2] == ("progress: 0/2 jobs done; running: c / aec / seed 0 train 60/100; "
                        "c / aec / seed 1 train 10/100")
    view.finish("a")
    view.update("a", "test", 1, 1)  # a late message from a finished job: ignored
    now[0] = 2 * STATUS_EVERY_S + 2
    view.update("b", "test", 0, 10)
    last = out.getvalue().splitlines()[-1]
    assert last.startswith("progress: 1/2 jobs done; running: c / aec / seed 1 test 0/10; "
                           "about ")
    assert len(out.getvalue().splitlines()) == 5  # the phase line of b's test, then status


def test_the_view_follows_the_console() -> None:
    log = Console(file=io.StringIO())
    tty = Console(file=io.StringIO(), force_terminal=True)
    assert type(progress_view(log, 1, {}, enabled=True)) is LineView
    assert type(progress_view(tty, 1, {}, enabled=True)) is BarView
    assert type(progress_view(tty, 1, {}, enabled=False)) is ProgressView


def test_the_eta_follows_the_running_jobs_rate_not_the_quick_jobs_done() -> None:
    """Five quick baselines (1 s each) finished, then two long training runs start: the
    ETA must come from the long runs' rate, not from the baselines' mean duration."""
    now = [0.0]
    titles = {f"quick{i}": f"q{i}" for i in range(5)} | {"long0": "l0", "long1": "l1",
                                                           "long2": "l2"}
    work = {key: 1_000 if key.startswith("quick") else 101_000 for key in titles}
    view = ProgressView(Console(file=io.StringIO()), len(titles), titles, work,
                        clock=lambda: now[0])
    for i in range(5):
        view.update(f"quick{i}", "train", 0, 1_000)
        now[0] += 1.0
        view.finish(f"quick{i}")
    view.update("long0", "train", 0, 100_000)
    view.update("long1", "train", 0, 100_000)
    now[0] += 50.0
    view.update("long0", "train", 50_000, 100_000)  # 1,000 it/s each, 2,000 together
    view.update("long1", "train", 50_000, 100_000)
    eta = view.eta_s()
    assert eta is not None
    assert eta == (3 * 101_000 - 100_000) / 2_000
    view.update("long0", "test", 500, 1_000)  # a new phase keeps what the last one did
    assert view.running["long0"].progressed == 100_500


def test_the_eta_ignores_a_job_s_start_up() -> None:
    """A job's first report (1 iteration, after a worker's imports) sets where its rate
    starts: no estimate until it moves, then the estimate of its rate since."""
    now = [0.0]
    view = ProgressView(Console(file=io.StringIO()), 1, {"a": "a"}, {"a": 100_001},
                        clock=lambda: now[0])
    now[0] = 30.0  # imports and compiling: no report yet
    view.update("a", "train", 1, 100_000)
    assert view.eta_s() is None
    now[0] += 10.0
    view.update("a", "train", 10_001, 100_000)  # 1,000 it/s since the first report
    assert view.eta_s() == (100_001 - 10_001) / 1_000
