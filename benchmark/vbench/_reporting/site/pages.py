"""HTML of the leaderboard site: static pages, no server; tables sort with tablesort.

Every page works from the file system: links and images are relative, scripts and the
style sheet sit in ``assets/`` beside the pages.
"""

from __future__ import annotations

import html
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from matplotlib import colormaps

from vbench._engine import metrics_catalog as catalog
from vbench._engine.metrics import Estimate
from vbench._reporting.leaderboard import RECOVERY_COLUMNS
from vbench._reporting.site.aggregates import Profile
from vbench._reporting.site.overview import Entry, Grid, RankedCondition
from vbench._reporting.site.paper import PaperValue, headline, paper_values
from vbench._reporting.site.records import ProvenanceGroup, RowRecord, ScenarioRecord

#: The error axis of every interval bar and of the heat map (deg, log scale).
AXIS_LOW, AXIS_HIGH = 0.01, 20.0
#: What a missing value sorts as (after every real error).
MISSING_SORT = "1e9"
KEY_COLUMNS = catalog.names(catalog.SITE_KEY)
COLUMN_TITLES = {
    catalog.TEST_MEDIAN.name: "test median", catalog.TEST_Q1.name: "test Q1",
    catalog.TEST_Q3.name: "test Q3", catalog.TAIL_MEAN.name: "tail mean",
    catalog.TAIL_MEDIAN.name: "tail median", catalog.AME_FINAL.name: "AME at the end",
}
TEST = catalog.TEST_MEDIAN.name

e = html.escape


def page(title: str, body: str, *, description: str = "") -> str:
    """A whole page: the shared head, ``body``, and the sorting scripts."""
    meta = f'<meta name="description" content="{e(description)}">' if description else ""
    return (
        '<!doctype html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{e(title)}</title>\n{meta}\n"
        '<link rel="stylesheet" href="assets/site.css">\n</head>\n<body>\n'
        f"{body}\n"
        '<script src="assets/tablesort.min.js"></script>\n'
        '<script src="assets/tablesort.number.min.js"></script>\n'
        '<script src="assets/site.js"></script>\n</body>\n</html>\n')


def _position(value: float, width: float) -> float:
    clipped = min(max(value, AXIS_LOW), AXIS_HIGH)
    return width * math.log(clipped / AXIS_LOW) / math.log(AXIS_HIGH / AXIS_LOW)


def interval_bar(score: Estimate, paper: PaperValue | None = None, width: int = 120) -> str:
    """An inline SVG: the 95% interval as a bar, the mean as a dot, the paper's value (if
    it is of the same metric) as a tick, on the shared log axis."""
    height = 14
    low, high, mean = (_position(v, width) for v in (score.low, score.high, score.mean))
    label = f"mean {score.mean:.3g} deg, 95% CI {score.low:.3g} to {score.high:.3g}"
    parts = [f'<line x1="0" y1="7" x2="{width}" y2="7" class="axis"/>',
             *(f'<line x1="{_position(t, width):.1f}" y1="3" x2="{_position(t, width):.1f}" '
               f'y2="11" class="grid"/>' for t in (0.1, 1.0, 10.0)),
             f'<rect x="{low:.1f}" y="4" width="{max(high - low, 1.5):.1f}" height="6" '
             f'class="ci"/>',
             f'<circle cx="{mean:.1f}" cy="7" r="3" class="mean"/>']
    if paper is not None:
        x = _position(paper.value, width)
        parts.append(f'<path d="M{x:.1f} 1 l3 3 l-3 3 l-3 -3 z" class="paper"/>')
        label += f"; paper {paper.value:g}"
    return (f'<svg class="bar" width="{width}" height="{height}" viewBox="0 0 {width} '
            f'{height}" role="img" aria-label="{e(label)}"><title>{e(label)}</title>'
            + "".join(parts) + "</svg>")


def _sort_value(value: float) -> str:
    return MISSING_SORT if not math.isfinite(value) else f"{value:.6g}"


def _cell(score: Estimate | None, digits: int = 2) -> str:
    if score is None or not score.count:
        return f'<td data-sort="{MISSING_SORT}">-</td>'
    return f'<td data-sort="{_sort_value(score.mean)}">{e(score.format(digits))}</td>'


def table(header: Sequence[tuple[str, bool]], rows: Iterable[str], *, caption: str = "",
          sortable: bool = True, css: str = "") -> str:
    """A table in a scrolling wrapper; ``header`` is (title, numeric) per column."""
    number = ' data-sort-method="number"'
    head = "".join(f'<th scope="col"{number if numeric else ""}>{e(title)}</th>'
                   for title, numeric in header)
    classes = " ".join(c for c in (css, "sortable" if sortable else "") if c)
    cap = f"<caption>{caption}</caption>" if caption else ""
    return (f'<div class="scroll"><table class="{classes}">{cap}<thead><tr>{head}</tr>'
            f"</thead><tbody>\n" + "\n".join(rows) + "\n</tbody></table></div>")


def scenario_href(name: str) -> str:
    return f"{name}.html"


# --- the overview -----------------------------------------------------------------------

def ranking_card(condition: RankedCondition, ranked: Sequence[Entry]) -> str:
    rows = []
    for rank, entry in enumerate(ranked, start=1):
        paper = headline(entry.paper, TEST)
        same_metric = paper if paper is not None and paper.metric == TEST else None
        rows.append(
            f'<tr><td data-sort="{rank}">{rank}</td>'
            f'<th scope="row"><a href="{scenario_href(entry.scenario)}">'
            f"{e(entry.controller)}</a></th>"
            f"{_cell(entry.score)}"
            f'<td data-sort="{_sort_value(entry.score.mean)}">'
            f"{interval_bar(entry.score, same_metric, width=100)}</td>"
            f'<td>{e(paper.format()) if paper else ""}</td>'
            f'<td data-sort="{entry.score.count}">{entry.score.count}</td></tr>')
    slug = _slug(condition.title)
    return (f'<article class="card" id="{slug}"><h3>{e(condition.title)}</h3>'
            + table((("#", True), ("controller", False), ("test median", True),
                     ("95% CI", True), ("paper", False), ("n", True)), rows,
                    css="rank") + "</article>")


def _slug(text: str) -> str:
    return "".join(ch if ch.isalnum() else "-" for ch in text.lower()).strip("-")


def _colour(value: float) -> tuple[str, str]:
    """Background (the viridis map on the log axis, reversed: dark is a large error) and a
    readable text colour."""
    share = _position(value, 1.0)
    red, green, blue, _ = colormaps["viridis"](1.0 - share)
    luminance = 0.2126 * red + 0.7152 * green + 0.0722 * blue
    background = f"#{int(red * 255):02x}{int(green * 255):02x}{int(blue * 255):02x}"
    return background, "#000" if luminance > 0.45 else "#fff"


def heat_map(found: Grid) -> str:
    header = "".join(f'<th scope="col">{e(c.title)}</th>' for c in found.conditions)
    rows = []
    for controller in found.controllers:
        cells = []
        for condition in found.conditions:
            entry = found.cells.get((controller, condition))
            if entry is None:
                cells.append('<td class="empty">·</td>')
                continue
            background, text = _colour(entry.score.mean)
            cells.append(f'<td style="background:{background};color:{text}" '
                         f'title="{e(entry.scenario)}: {entry.score.format(3)}">'
                         f'<a href="{scenario_href(entry.scenario)}" style="color:{text}">'
                         f"{entry.score.mean:.2f}</a></td>")
        rows.append(f'<tr><th scope="row">{e(controller)}</th>{"".join(cells)}</tr>')
    return (f'<div class="scroll"><table class="heat"><thead><tr><th scope="col">controller'
            f"</th>{header}</tr></thead><tbody>\n" + "\n".join(rows) + "\n</tbody></table></div>")


def improvement_table(controllers: Sequence[str],
                      matrix: dict[tuple[str, str], Estimate]) -> str:
    header = [("P(row errs less than column)", False), *((name, True) for name in controllers)]
    rows = []
    for first in controllers:
        cells = []
        for second in controllers:
            estimate = matrix.get((first, second))
            if first == second or estimate is None or not estimate.count:
                cells.append(f'<td data-sort="{MISSING_SORT}">-</td>')
            else:
                cells.append(f'<td data-sort="{estimate.mean:.4f}" title="over '
                             f'{estimate.count} conditions">{e(estimate.format(2))}</td>')
        rows.append(f'<tr><th scope="row">{e(first)}</th>{"".join(cells)}</tr>')
    return table(header, rows, css="improvement")


def provenance_table(entries: Sequence[ProvenanceGroup]) -> str:
    dirty = ' <strong class="dirty">dirty tree</strong>'
    rows = []
    for p in entries:
        dates = p.first[:10] if p.first[:10] == p.last[:10] else f"{p.first[:10]} to {p.last[:10]}"
        rows.append(f"<tr><td><code>{e(p.revision[:12])}</code>{dirty if p.dirty else ''}</td>"
                    f"<td>{e(p.versions)}</td><td>{e(p.host)}</td><td>{e(dates)}</td>"
                    f'<td data-sort="{p.runs}">{p.runs}</td></tr>')
    return table((("git revision", False), ("versions", False), ("machine", False),
                  ("date", False), ("runs", True)), rows, css="provenance")


# --- a scenario's page ------------------------------------------------------------------

@dataclass(frozen=True)
class Figure:
    """An image beside a page, and what it shows."""

    file: str
    caption: str


def _mark(row: RowRecord) -> str:
    if not row.mark:
        return ""
    kind = "verified" if row.mark.startswith("verified") else "unverified"
    return f' <span class="mark {kind}">{e(row.mark)}</span>'


def _row_head(row: RowRecord) -> str:
    return (f'<th scope="row">{e(row.condition)}</th><td>{e(row.controller)}{_mark(row)}</td>'
            f'<td data-sort="{len(row.runs)}">{len(row.runs)}</td>')


def results_table(record: ScenarioRecord) -> str:
    """The key columns, with the interval bar and the paper's value where it has one."""
    columns = [c for c in (*KEY_COLUMNS, *RECOVERY_COLUMNS) if c in record.columns]
    rows = []
    for row in record.rows:
        paper = paper_values(record.scenario, row.plugin, row.insult, row.backend, row.trained)
        test = headline(paper, TEST)
        bar = (interval_bar(row.cells[TEST],
                            test if test is not None and test.metric == TEST else None)
               if row.value(TEST) else "")
        rows.append("<tr>" + _row_head(row) + "".join(_cell(row.value(c)) for c in columns)
                    + f"<td>{bar}</td>"
                    + f'<td>{e(", ".join(p.format() for p in paper))}</td></tr>')
    header = [("condition", False), ("controller", False), ("seeds", True),
              *((COLUMN_TITLES.get(c, c), True) for c in columns), ("test median, 95% CI", False),
              ("paper", False)]
    return table(header, rows, css="results")


def full_table(record: ScenarioRecord) -> str:
    """Every column the record has, learned summaries included."""
    names = list(record.columns) + sorted({name for row in record.rows for name in row.cells
                                           if name not in record.columns})
    rows = ["<tr>" + _row_head(row) + f"<td>{e(row.backend)}</td><td>{e(row.insult)}</td>"
            + "".join(_cell(row.value(name), 3) for name in names) + "</tr>"
            for row in record.rows]
    header = [("condition", False), ("controller", False), ("seeds", True), ("backend", False),
              ("insult", False), *((name, True) for name in names)]
    return table(header, rows, css="full")


def figures_html(figures: Sequence[Figure]) -> str:
    return "\n".join(f'<figure><a href="{e(f.file)}"><img src="{e(f.file)}" alt="{e(f.caption)}" '
                     f'loading="lazy"></a><figcaption>{e(f.caption)}</figcaption></figure>'
                     for f in figures)


def profile_caption(profiles: Sequence[Profile], conditions: Sequence[RankedCondition]) -> str:
    names = ", ".join(p.controller for p in profiles)
    return (f"Performance profiles: the share of runs whose greedy test median is at most "
            f"each error (mean over the {len(conditions)} conditions all of {names} ran: "
            f"{', '.join(c.title for c in conditions)}), with 95% stratified-bootstrap bands.")
