"""The paper's figures from stored runs: AME during training (Fig. 3) and test errors (Fig. 5),
and the AME around an insult's onset and offset."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FuncFormatter

from vbench._engine.metrics import block_means, bootstrap_mean, stimulus_errors, training_curve
from vbench._engine.recovery_metrics import PRE_STIMULI, Events, first_stimulus_at, schedule_events
from vbench._engine.results import ResultStore, RunRow
from vbench._reporting.fixation import Fixation
from vbench._reporting.grouping import group_runs, natural_key
from vbench.api import COMMAND_PROBE


def _groups(runs: Sequence[RunRow]) -> dict[str, list[RunRow]]:
    """Seeds of one configuration, labelled as the leaderboard does."""
    return {f"{condition} / {controller}": members
            for _, condition, controller, members in group_runs(runs)}


#: More lines than this on one AME plot, and it gets a panel per condition instead.
MAX_LINES = 8


def ame_curves(store: ResultStore, runs: Sequence[RunRow], path: Path, title: str) -> bool:
    """AME against training iterations: mean over seeds, shaded one standard deviation.

    One panel, or, past ``MAX_LINES`` lines of several conditions, a panel per condition
    (a controller keeps its colour across them). Returns False, drawing nothing, if no
    run trained.
    """
    trained = [run for run in runs if run.trained]
    if not trained:
        return False
    groups = group_runs(trained)
    conditions = list(dict.fromkeys(condition for _, condition, _, _ in groups))
    split = len(groups) > MAX_LINES and len(conditions) > 1
    panels = conditions if split else [None]
    columns = 2 if split else 1
    rows = -(-len(panels) // columns)
    figure, grid = plt.subplots(rows, columns, squeeze=False, sharex=True, sharey=True,
                                figsize=(8, 4.5) if not split else (12, 3.2 * rows))
    controllers = list(dict.fromkeys(controller for _, _, controller, _ in groups))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for index, panel in enumerate(panels):
        axes = grid[index // columns][index % columns]
        for _, condition, controller, group in groups:
            if panel is not None and condition != panel:
                continue
            train = group[0].protocol.train  # one configuration per group
            period = train.stimulus_period
            curves = [training_curve(store.series(run.id, "train/error"), period,
                                     train.ame_window) for run in group]
            length = min(len(c) for c in curves)
            stack = np.stack([c[:length] for c in curves])
            iterations = (np.arange(length) + 1) * period
            mean, spread = stack.mean(axis=0), stack.std(axis=0)
            label = controller if split else f"{condition} / {controller}"
            colour = colours[controllers.index(controller) % len(colours)] if split else None
            (line,) = axes.plot(iterations, mean, label=f"{label} (n={len(group)})", lw=1.0,
                                color=colour)
            axes.fill_between(iterations, mean - spread, mean + spread,
                              color=line.get_color(), alpha=0.15, lw=0)
        axes.set_yscale("log")
        axes.set_xlabel("training iteration", fontsize=8 if split else None)
        axes.set_ylabel("AME (deg)", fontsize=8 if split else None)
        axes.set_title(title if panel is None else panel, fontsize=None if panel is None else 9)
        axes.grid(True, which="both", alpha=0.3)
        axes.legend(fontsize=6 if split else 7)
    for index in range(len(panels), rows * columns):
        grid[index // columns][index % columns].set_visible(False)
    if split:
        figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=120 if not split else 110)
    plt.close(figure)
    return True


def error_boxes(store: ResultStore, runs: Sequence[RunRow], path: Path, title: str) -> bool:
    """Box plots of the greedy test's vergence errors (all seeds pooled), as Fig. 5.

    Returns False, drawing nothing, if no run was tested.
    """
    labels, data = [], []
    for label, group in _groups(runs).items():
        errors = []
        for run in group:
            if "test/error" in store.series_names(run.id):
                period = run.protocol.test.stimulus_period
                errors.append(stimulus_errors(store.series(run.id, "test/error"), period))
        if errors:
            labels.append(label)
            data.append(np.concatenate(errors))
    if not data:
        return False
    figure, axes = plt.subplots(figsize=(min(16.0, max(4.0, 0.6 * len(data) + 2)), 4.5))
    axes.boxplot(data, showfliers=False, whis=1.5)
    axes.set_xticks(range(1, len(labels) + 1), labels, rotation=30, ha="right", fontsize=7)
    axes.set_ylabel("|vergence error| at the last step of a stimulus (deg)")
    axes.set_title(title)
    axes.grid(True, axis="y", alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return True


def _around(curve: np.ndarray, events: Events, kind: str, period: int
            ) -> tuple[int, np.ndarray] | None:
    """(first stimulus relative to the event, AME) from up to ``PRE_STIMULI`` stimuli before
    an event to the next event (or the end), or None if the run has no such event."""
    at = getattr(events, kind)
    if at is None:
        return None
    event = first_stimulus_at(at, period)
    floor = 0
    stop = curve.size
    if kind == "offset" and events.onset is not None and events.onset < at:
        floor = first_stimulus_at(events.onset, period)
    if kind == "onset" and events.offset is not None and events.offset > at:
        stop = first_stimulus_at(events.offset, period)
    start = max(floor, event - PRE_STIMULI)
    return start - event, curve[start:stop]


def recovery_curves(store: ResultStore, runs: Sequence[RunRow], path: Path, title: str
                    ) -> bool:
    """The AME (eq. 8, a centred window) around the insults' onset and offset: a row of
    panels per condition, one per event, a line per controller (mean over seeds, shaded
    between the lowest and the highest seed), x in training iterations from the event; a
    drift's end is dotted.
    Returns False, drawing nothing, if no trained run has an onset after 0 or an offset.
    """
    Line = tuple[str, np.ndarray, np.ndarray, int, int | None]
    panels: dict[tuple[str, str], list[Line]] = {}
    for _, condition, controller, group in group_runs(run for run in runs if run.trained):
        events = schedule_events(item.schedule for item in group[0].config.perturbations)
        if not events.any:
            continue
        train = group[0].protocol.train
        period = train.stimulus_period
        curves = [training_curve(store.series(run.id, "train/error"), period,
                                 train.ame_window) for run in group]
        for kind in ("onset", "offset"):
            pieces = [piece for curve in curves
                      if (piece := _around(curve, events, kind, period)) is not None]
            length = min((piece[1].size for piece in pieces), default=0)
            if length == 0:
                continue
            stack = np.stack([piece[1][:length] for piece in pieces])
            iterations = (pieces[0][0] + np.arange(length)) * period
            panels.setdefault((condition, kind), []).append(
                (f"{controller} (n={len(pieces)})", iterations, stack, getattr(events, kind),
                 None if events.settled is None or events.onset is None
                 else events.settled - events.onset))
    if not panels:
        return False
    conditions = list(dict.fromkeys(condition for condition, _ in panels))
    kinds = [kind for kind in ("onset", "offset") if any(k == kind for _, k in panels)]
    figure, grid = plt.subplots(len(conditions), len(kinds), squeeze=False,
                                figsize=(6.0 * len(kinds), 3.4 * len(conditions)))
    for r, condition in enumerate(conditions):
        for c, kind in enumerate(kinds):
            axes = grid[r][c]
            lines = panels.get((condition, kind))
            if not lines:
                axes.set_visible(False)
                continue
            for label, iterations, stack, _, _ in lines:
                (line,) = axes.plot(iterations, stack.mean(axis=0), label=label, lw=1.2)
                axes.fill_between(iterations, stack.min(axis=0), stack.max(axis=0),
                                  color=line.get_color(), alpha=0.15, lw=0)
            at = ", ".join(str(event) for event in sorted({line[3] for line in lines}))
            axes.axvline(0.0, color="grey", lw=0.8, ls="--")
            if kind == "onset":
                for settled in sorted({line[4] for line in lines if line[4] is not None}):
                    axes.axvline(settled, color="grey", lw=0.8, ls=":")
                    at += f"; drift ends at {settled:+d}"
            axes.set_yscale("log")
            axes.set_xlabel(f"training iterations from the {kind} (at {at})", fontsize=8)
            axes.set_ylabel("AME (deg)", fontsize=8)
            axes.set_title(f"{condition}: after the {kind}", fontsize=9)
            axes.grid(True, which="both", alpha=0.3)
            axes.legend(fontsize=6)
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return True


#: Series every run has; the rest of ``train/*`` are the controllers' own diagnostics.
PROTOCOL_SERIES = ("train/error", "train/error_raw")


def diagnostic_curves(store: ResultStore, runs: Sequence[RunRow], path: Path, title: str,
                      block: int = 1000) -> bool:
    """The controllers' training diagnostics (e.g. an AEC's reconstruction error per scale)
    in blocks of ``block`` iterations (fewer in a short run: 20 blocks at least), mean over
    seeds: a panel per diagnostic, as Fig. 7. Returns False, drawing nothing, if no run
    recorded a diagnostic.
    """
    panels: dict[str, dict[str, list[tuple[int, np.ndarray]]]] = {}
    for label, group in _groups(runs).items():
        for run in group:
            for name in store.series_names(run.id):
                if name.startswith("train/") and name not in PROTOCOL_SERIES:
                    values = store.series(run.id, name)
                    size = max(1, min(block, len(values) // 20))
                    panels.setdefault(name, {}).setdefault(label, []).append(
                        (size, block_means(values, size)))
    if not panels:
        return False
    figure, grid = plt.subplots(1, len(panels), squeeze=False,
                                figsize=(4.5 * len(panels), 3.6))
    for axes, (name, groups) in zip(grid[0], sorted(panels.items()), strict=True):
        for label, curves in groups.items():
            size = curves[0][0]  # one configuration per group: the same length
            length = min(len(curve) for _, curve in curves)
            mean = np.nanmean(np.stack([curve[:length] for _, curve in curves]), axis=0)
            axes.plot((np.arange(length) + 1) * size, mean, lw=1.2,
                      label=f"{label} (n={len(curves)})")
        axes.set_title(name.removeprefix("train/"), fontsize=9)
        axes.set_xlabel("training iteration", fontsize=8)
        axes.grid(True, alpha=0.3)
        axes.legend(fontsize=6)
    figure.suptitle(f"{title} (block means)")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return True


def landscape_figure(curves: Sequence[tuple[str, str, np.ndarray, dict[str, np.ndarray]]],
                     path: Path, title: str) -> None:
    """Probe values against the vergence offset: a row per controller, a panel per value.

    ``curves`` holds (condition, controller, offsets, {name: mean over stimuli}) per run;
    a condition's seeds are drawn as thin lines of one colour, their mean as a thick one.
    """
    controllers = sorted({controller for _, controller, _, _ in curves})
    names = {c: sorted({n for _, controller, _, v in curves if controller == c for n in v})
             for c in controllers}
    columns = max(len(v) for v in names.values())
    figure, grid = plt.subplots(len(controllers), columns, squeeze=False,
                                figsize=(3.6 * columns, 3.0 * len(controllers)))
    conditions = sorted({condition for condition, _, _, _ in curves}, key=natural_key)
    colours = {c: plt.get_cmap("viridis")(i / max(1, len(conditions) - 1))
               for i, c in enumerate(conditions)}
    for r, controller in enumerate(controllers):
        for c in range(columns):
            axes = grid[r][c]
            if c >= len(names[controller]):
                axes.set_visible(False)
                continue
            name = names[controller][c]
            for condition in conditions:
                runs = [(x, v[name]) for cond, ctrl, x, v in curves
                        if cond == condition and ctrl == controller and name in v]
                if not runs:
                    continue
                for x, y in runs:
                    axes.plot(x, y, color=colours[condition], lw=0.6, alpha=0.35)
                x = runs[0][0]
                mean = np.nanmean(np.stack([y for _, y in runs]), axis=0)
                axes.plot(x, mean, color=colours[condition], lw=1.8,
                          label=f"{condition} (n={len(runs)})")
            if name == COMMAND_PROBE:
                x = curves[0][2]
                axes.plot(x, -x, color="grey", lw=0.8, ls="--", label="ideal")
                axes.axhline(0.0, color="grey", lw=0.4)
            axes.axvline(0.0, color="grey", lw=0.6)
            axes.set_title(f"{controller}: {name}", fontsize=9)
            axes.set_xlabel("vergence offset from the target (deg)", fontsize=8)
            axes.grid(True, alpha=0.3)
            axes.legend(fontsize=6)
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def fixation_figure(runs: Sequence[tuple[str, Sequence[Fixation]]], path: Path,
                    title: str) -> None:
    """Per probe stimulus: the vergence where the controller rests against the target's
    (on the diagonal: it fixates the target), and how much of its window the target's
    surface fills there, against the target's depth; a colour per run."""
    figure, (where, filled) = plt.subplots(1, 2, figsize=(10.0, 4.0))
    colours = plt.get_cmap("tab10")
    for index, (label, found) in enumerate(runs):
        resting = [item for item in found if item.rests]
        colour = colours(index % 10)
        where.scatter([item.target_vergence_deg for item in resting],
                      [item.rest_vergence_deg for item in resting], s=14, color=colour,
                      alpha=0.7, label=label)
        filled.scatter([item.target_depth_m for item in resting],
                       [item.shares_at_rest.get(item.target_surface, 0.0) for item in resting],
                       s=14, color=colour, alpha=0.7)
    every = [item.target_vergence_deg for _, found in runs for item in found]
    if every:
        span = [min(every), max(every)]
        where.plot(span, span, color="grey", lw=0.8, ls="--", label="on the target")
    where.set_xlabel("target vergence (deg)")
    where.set_ylabel("vergence at rest (deg; a limit: pushed there)")
    filled.set_xlabel("target depth (m)")
    filled.set_ylabel("share of the window the target's surface fills, at rest")
    filled.set_ylim(-0.02, 1.02)
    for axes in (where, filled):
        axes.grid(True, alpha=0.3)
    where.legend(fontsize=6)
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _plain_tick(value: float, _: object) -> str:
    """A log axis's tick as a plain number, labelled at 1, 2, 3 and 5 of each decade."""
    if value <= 0:
        return ""
    mantissa = value / 10 ** np.floor(np.log10(value))
    return f"{value:g}" if any(abs(mantissa - m) < 1e-6 for m in (1, 2, 3, 5)) else ""


def seed_spread(runs: Sequence[RunRow], path: Path, title: str, metric: str,
                references: Mapping[str, float]) -> bool:
    """Each seed's ``metric`` as a dot, a panel per condition and a column per controller,
    with the mean over seeds and its 95% bootstrap interval beside the dots, and a dashed
    line at ``references[condition]`` (e.g. the paper's value) where there is one.

    Returns False, drawing nothing, if no configuration has two seeds with the metric.
    """
    groups = [(condition, controller, [run.metrics[metric] for run in members
                                       if np.isfinite(run.metrics.get(metric, np.nan))])
              for _, condition, controller, members in group_runs(runs)]
    if not any(len(values) > 1 for _, _, values in groups):
        return False
    conditions = list(dict.fromkeys(condition for condition, _, _ in groups))
    controllers = sorted({controller for _, controller, _ in groups})
    columns = min(3, len(conditions))
    rows = -(-len(conditions) // columns)
    width = max(3.6, 0.45 * len(controllers) + 1.4)
    figure, grid = plt.subplots(rows, columns, squeeze=False, sharey=True,
                                figsize=(width * columns, 3.4 * rows))
    for index, condition in enumerate(conditions):
        axes = grid[index // columns][index % columns]
        for condition_of, controller, values in groups:
            if condition_of != condition or not values:
                continue
            x = controllers.index(controller)
            jitter = np.linspace(-0.12, 0.12, len(values)) if len(values) > 1 else [0.0]
            axes.scatter(x - 0.1 + np.asarray(jitter), values, s=12, color="tab:blue",
                         alpha=0.7, zorder=3)
            estimate = bootstrap_mean(values)
            axes.errorbar([x + 0.2], [estimate.mean],
                          yerr=[[estimate.mean - estimate.low], [estimate.high - estimate.mean]],
                          fmt="s", ms=4, color="black", capsize=3, lw=1.0, zorder=4)
        if condition in references:
            axes.axhline(references[condition], color="tab:red", ls="--", lw=1.0,
                         label=f"paper {references[condition]:g}")
            axes.legend(fontsize=7, loc="best")
        axes.set_yscale("log")
        axes.yaxis.set_major_formatter(FuncFormatter(_plain_tick))
        axes.yaxis.set_minor_formatter(FuncFormatter(_plain_tick))
        axes.set_xticks(range(len(controllers)), controllers, rotation=40, ha="right",
                        fontsize=7)
        axes.set_title(condition, fontsize=9)
        axes.grid(True, which="both", axis="y", alpha=0.3)
        if index % columns == 0:
            axes.set_ylabel(f"{metric} (deg)", fontsize=8)
    for index in range(len(conditions), rows * columns):
        grid[index // columns][index % columns].set_visible(False)
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return True
