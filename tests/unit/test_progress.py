"""Progress without a terminal: a line per job phase, a status line at most every 30 s."""

from __future__ import annotations

import io

from rich.console import Console

from vbench.progress import STATUS_EVERY_S, BarView, LineView, ProgressView, progress_view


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
