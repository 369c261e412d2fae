"""The leaderboard site from the published records: ``index.html`` (the overview) and a
page per scenario, with the style sheet and scripts in ``assets/``."""

from __future__ import annotations

import html
import importlib.resources
import itertools
import re
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from vbench._engine.metrics import Estimate
from vbench._reporting.site import pages
from vbench._reporting.site.aggregates import (
    Profile,
    performance_profile,
    probability_of_improvement,
)
from vbench._reporting.site.overview import (
    HEADLINE_METRIC,
    Entry,
    Grid,
    RankedCondition,
    by_condition,
    entries,
)
from vbench._reporting.site.overview import grid as make_grid
from vbench._reporting.site.paper import PAPER_SCENARIOS, STUDY_SCENARIOS
from vbench._reporting.site.records import ProvenanceGroup, ScenarioRecord, read_records

ASSETS = ("site.css", "site.js", "tablesort.min.js", "tablesort.number.min.js",
          "tablesort.LICENCE")
PROFILE_FIGURE = "profiles.png"
FIGURE_CAPTIONS = {
    "ame": "The AME (eq. 8) during training: mean over seeds, shaded one standard deviation.",
    "test": "Greedy test errors per condition and controller (box plots, as the paper's "
            "Fig. 5).",
    "diagnostics": "The controllers' own diagnostics during training.",
    "landscape": "What each trained controller makes of frames at known offsets from the "
                 "target.",
    "fixation": "Where each trained controller comes to rest per probe stimulus, and how "
                "much of its window the target's surface fills there.",
    "seeds": "Each seed's greedy test median (dots), a panel per condition, with the mean "
             "and its 95% bootstrap interval (black) and the paper's value (dashed red) "
             "where it gives one.",
    "recovery": "The windowed error around the insult's onset (and its removal), per "
                "controller.",
}
e = html.escape


def _figures(folder: Path, name: str) -> list[pages.Figure]:
    """The scenario's figures: ``<name>_*.png``, but for another scenario's whose name
    starts as this one's does (``control_starts_0_10_ame.png`` is not the control's)."""
    longer = [other.stem for other in folder.glob(f"{name}_*.csv")]
    found = []
    for path in sorted(folder.glob(f"{name}_*.png")):
        if any(path.stem.startswith(f"{other}_") for other in longer):
            continue
        kind = path.stem.removeprefix(f"{name}_")
        bases = re.fullmatch(r"(?:(.+)_)?bases(_tuning)?_seed(\d+)", kind)
        if bases:
            condition, tuning, seed = bases.groups()
            where = f" under {condition}" if condition else ""
            caption = (f"What the AEC's bases encode{where}, seed {seed} (histograms)."
                       if tuning else f"The bases the AEC learned{where}, seed {seed}.")
        else:
            caption = FIGURE_CAPTIONS.get(kind, kind.replace("_", " "))
        found.append(pages.Figure(path.name, f"{name}: {caption}"))
    return found


def scenario_page(folder: Path, record: ScenarioRecord) -> str:
    figures = _figures(folder, record.scenario)
    paper = (" It repeats one of the paper's own experiments: the paper's values stand beside "
             "ours." if record.scenario in PAPER_SCENARIOS else
             " It changes vbench's own choices under the paper's insults: the paper's values "
             "stand beside the AEC's rows." if record.scenario in STUDY_SCENARIOS else "")
    body = [
        '<header><nav><a href="index.html">vbench leaderboard</a></nav>',
        f"<h1>{e(record.scenario)}</h1>",
        f"<p>{e(record.description or 'A vbench scenario.')}{paper}</p></header>",
        "<main>",
        '<section id="results"><h2>Results</h2>',
        "<p>Mean over seeds with its 95% bootstrap interval, degrees (lower is better); "
        "click a column's header (or focus it and press Enter) to sort. The greedy test: "
        "frozen learning on held-out textures; the tail: the last 1,000 training stimuli; "
        "the AME: eq. 8 at the end of training.</p>",
        pages.results_table(record),
        f'<details><summary>All columns</summary>{pages.full_table(record)}'
        f'<p><a href="{e(record.scenario)}.csv">{e(record.scenario)}.csv</a></p></details>',
        "</section>",
    ]
    if figures:
        body += ['<section id="figures"><h2>Figures</h2>', pages.figures_html(figures),
                 "</section>"]
    body += ['<section id="provenance"><h2>Provenance</h2>',
             "<p>The code and machines the runs came from (a dirty tree had uncommitted "
             "changes).</p>", pages.provenance_table(record.provenance), "</section>",
             "</main>"]
    return pages.page(f"{record.scenario}: vbench leaderboard", "\n".join(body),
                      description=record.description)


def _scores(found: Grid, controller: str) -> dict[str, list[float]]:
    return {condition.title: [run.metrics.get(HEADLINE_METRIC, float("nan"))
                              for run in entry.row.runs]
            for (name, condition), entry in found.cells.items() if name == controller}


def _profiles(found: Grid) -> tuple[list[Profile], list[RankedCondition]]:
    controllers = list(found.controllers)
    common = found.common(controllers)
    while controllers and len(common) < 3:  # drop the least-covered until 3 are shared
        controllers.pop()
        common = found.common(controllers)
    tasks = [c.title for c in common]
    return [performance_profile(name, _scores(found, name), tasks)
            for name in controllers], common


def draw_profiles(profiles: Sequence[Profile], path: Path) -> None:
    figure, axes = plt.subplots(figsize=(6.5, 4.0))
    for profile in profiles:
        axes.plot(profile.thresholds, profile.share, label=profile.controller)
        axes.fill_between(profile.thresholds, profile.low, profile.high, alpha=0.2)
    axes.set_xscale("log")
    axes.set_xlabel("greedy test median at most (deg)")
    axes.set_ylabel("share of runs")
    axes.set_ylim(0, 1.02)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize="small")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _improvements(found: Grid, controllers: Sequence[str]) -> dict[tuple[str, str], Estimate]:
    tasks = [c.title for c in found.conditions]
    scores = {name: _scores(found, name) for name in controllers}
    out = {}
    for first, second in itertools.permutations(controllers, 2):
        shared = [t for t in tasks if t in scores[first] and t in scores[second]]
        out[(first, second)] = probability_of_improvement(scores[first], scores[second],
                                                          shared)
    return out


def overview_page(folder: Path, records: Sequence[ScenarioRecord]) -> str:
    found = entries(records)
    ranked = by_condition(found)
    found_grid = make_grid(found)
    profiles, common = _profiles(found_grid)
    if profiles:
        draw_profiles(profiles, folder / PROFILE_FIGURE)
    else:
        (folder / PROFILE_FIGURE).unlink(missing_ok=True)
    names = [r.scenario for r in records]
    nav = " · ".join(f'<a href="{pages.scenario_href(n)}">{e(n)}</a>' for n in names)
    body = [
        "<header><h1>vbench leaderboard</h1>",
        "<p>Vergence controllers on the paper's protocol (Lonini et al. 2013): online "
        "training, then a greedy test on held-out textures. The headline score is the "
        "greedy test median (degrees; lower is better), the mean over seeds with its 95% "
        "bootstrap interval. Bars share one log axis (ticks at 0.1, 1 and 10 deg); a "
        "diamond marks the paper's value where it reports the same metric; n is the number of "
        "seeds.</p>",
        f'<nav aria-label="scenarios"><strong>Scenarios:</strong> {nav}</nav></header>',
        "<main>",
        '<section id="ranking"><h2>Ranked per condition</h2>',
        '<div class="cards">', *(pages.ranking_card(c, r) for c, r in ranked), "</div>",
        "</section>",
    ]
    if found_grid.controllers:
        body += ['<section id="heatmap"><h2>Controllers x insults</h2>',
                 "<p>Greedy test median (deg) of each controller under each insult on the "
                 "planar scene; darker is a larger error (viridis on the log axis). A cell "
                 "links to its scenario.</p>", pages.heat_map(found_grid), "</section>"]
    if profiles:
        controllers = [p.controller for p in profiles]
        caption = e(pages.profile_caption(profiles, common))
        body += ['<section id="aggregates"><h2>Across conditions</h2>',
                 f'<figure><img src="{PROFILE_FIGURE}" alt="{caption}">'
                 f"<figcaption>{caption}</figcaption></figure>",
                 "<p>Probability of improvement (after rliable): the chance that a run of "
                 "the row's controller has a lower greedy test median than a run of the "
                 "column's, averaged over the conditions both ran, with a 95% "
                 "stratified-bootstrap interval.</p>",
                 pages.improvement_table(controllers, _improvements(found_grid, controllers)),
                 "</section>"]
    provenance = [p for r in records for p in r.provenance]
    body += ['<section id="provenance"><h2>Provenance</h2>',
             "<p>Every published run's code revision, versions and machine.</p>",
             pages.provenance_table(_merge(provenance)), "</section>", "</main>"]
    return pages.page("vbench leaderboard", "\n".join(body),
                      description="Vergence controllers ranked under camera insults")


def _merge(entries_: Sequence[ProvenanceGroup]) -> list[ProvenanceGroup]:
    merged: dict[tuple[str, bool, str, str], ProvenanceGroup] = {}
    for p in entries_:
        key = (p.revision, p.dirty, p.versions, p.host)
        old = merged.get(key)
        merged[key] = p if old is None else ProvenanceGroup(
            p.revision, p.dirty, p.versions, p.host, min(old.first, p.first),
            max(old.last, p.last), old.runs + p.runs)
    return [merged[key] for key in sorted(merged)]


def build_site(folder: Path) -> list[Path]:
    """Write the site into ``folder`` from its ``data/`` records; the pages written."""
    records = read_records(folder)
    assets = folder / "assets"
    assets.mkdir(parents=True, exist_ok=True)
    source = importlib.resources.files("vbench._reporting.site") / "assets"
    for name in ASSETS:
        (assets / name).write_bytes((source / name).read_bytes())
    written = []
    for record in records:
        path = folder / pages.scenario_href(record.scenario)
        path.write_text(scenario_page(folder, record), encoding="utf-8")
        written.append(path)
    index = folder / "index.html"
    index.write_text(overview_page(folder, records), encoding="utf-8")
    return [index, *written]


__all__ = ["Entry", "build_site"]
