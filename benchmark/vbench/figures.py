"""The paper's figures from stored runs: AME during training (Fig. 3) and test errors (Fig. 5)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from vbench.leaderboard import group_runs
from vbench.metrics import stimulus_errors, training_curve
from vbench.results import ResultStore, RunRow


def _groups(runs: Sequence[RunRow]) -> dict[str, list[RunRow]]:
    """Seeds of one configuration, labelled as the leaderboard does."""
    return {f"{condition} / {controller}": members
            for _, condition, controller, members in group_runs(runs)}


def ame_curves(store: ResultStore, runs: Sequence[RunRow], path: Path, title: str) -> None:
    """AME against training iterations: mean over seeds, shaded one standard deviation."""
    figure, axes = plt.subplots(figsize=(8, 4.5))
    for label, group in _groups(runs).items():
        protocol = group[0].config["protocol"]["train"]  # one configuration per group
        period = protocol["stimulus_period"]
        curves = [training_curve(store.series(run.id, "train/error"), period,
                                 protocol["ame_window"]) for run in group]
        length = min(len(c) for c in curves)
        stack = np.stack([c[:length] for c in curves])
        iterations = (np.arange(length) + 1) * period
        mean, spread = stack.mean(axis=0), stack.std(axis=0)
        (line,) = axes.plot(iterations, mean, label=f"{label} (n={len(group)})", lw=1.2)
        axes.fill_between(iterations, mean - spread, mean + spread, color=line.get_color(),
                          alpha=0.15, lw=0)
    axes.set_yscale("log")
    axes.set_xlabel("training iteration")
    axes.set_ylabel("AME (deg)")
    axes.set_title(title)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def error_boxes(store: ResultStore, runs: Sequence[RunRow], path: Path, title: str) -> None:
    """Box plots of the greedy test's vergence errors (all seeds pooled), as Fig. 5."""
    labels, data = [], []
    for label, group in _groups(runs).items():
        errors = []
        for run in group:
            if "test/error" in store.series_names(run.id):
                period = run.config["protocol"]["test"]["stimulus_period"]
                errors.append(stimulus_errors(store.series(run.id, "test/error"), period))
        if errors:
            labels.append(label)
            data.append(np.concatenate(errors))
    if not data:
        return
    figure, axes = plt.subplots(figsize=(min(16.0, max(4.0, 0.6 * len(data) + 2)), 4.5))
    axes.boxplot(data, showfliers=False, whis=1.5)
    axes.set_xticks(range(1, len(labels) + 1), labels, rotation=30, ha="right", fontsize=7)
    axes.set_ylabel("|vergence error| at the last step of a stimulus (deg)")
    axes.set_title(title)
    axes.grid(True, axis="y", alpha=0.3)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)

