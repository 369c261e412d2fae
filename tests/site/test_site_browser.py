"""The leaderboard site in a real browser: headless Chromium opens every page from the
file system, both the published leaderboard/ and one published here from real runs.

No console errors, every image loads, every link resolves, a click (and Enter) sorts a
table, and nothing overflows a phone's width. A screenshot of each overview is kept in
``test-artifacts/`` (or ``$VBENCH_TEST_ARTIFACTS``).
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.remote.webdriver import WebDriver
from selenium.webdriver.support.ui import WebDriverWait
from support import REPO, write_scenario

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
ARTIFACTS = Path(os.environ.get("VBENCH_TEST_ARTIFACTS", REPO / "test-artifacts"))

SCENARIO = """
    [scenario]
    name = "site_check"
    description = "three baselines under three insults, for the site's browser test"
    seeds = 2
    seed = 7
    [protocol.train]
    iterations = 300
    [protocol.test]
    iterations = 1000
    [[controllers]]
    name = "correlation"
    [[controllers]]
    name = "zdf"
    [[controllers]]
    name = "random"
    [[conditions]]
    id = "clean"
    [[conditions]]
    id = "tilt2"
    perturbations = [{ name = "tilt", params = { angle = 2.0 } }]
    [[conditions]]
    id = "blur4"
    perturbations = [{ name = "blur", params = { sigma = 4.0 } }]
    """


def _vbench(*args: str, cwd: Path) -> None:
    done = subprocess.run([sys.executable, "-m", "vbench", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr


@pytest.fixture(scope="module")
def fresh_site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A leaderboard published from a real run of three baselines."""
    folder = tmp_path_factory.mktemp("site")
    path = write_scenario(folder, SCENARIO, "site_check.toml")
    _vbench("run", str(path), "--db", "results/site.db", "--jobs", "2", "--no-progress",
            cwd=folder)
    _vbench("leaderboard", "--db", "results/site.db", "--out", "board", cwd=folder)
    return folder / "board"


@pytest.fixture(scope="module")
def browser() -> Iterator[WebDriver]:
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1280,1000"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    try:
        yield driver
    finally:
        driver.quit()


def _open(browser: WebDriver, page: Path) -> None:
    browser.get(page.resolve().as_uri())
    browser.get_log("browser")  # what an earlier page logged is not this page's


def _load_every_image(browser: WebDriver) -> None:
    """Fetch the lazy images too, and wait until every image has loaded or failed: the
    page's load event does not wait for lazy images, so one near the fold may still be
    in flight when it fires."""
    browser.execute_script(
        "document.querySelectorAll('img[loading=lazy]').forEach(i => { i.loading = 'eager'; });")
    WebDriverWait(browser, 30).until(lambda driver: driver.execute_script(
        "return Array.from(document.images).every(i => i.complete);"))


def _problems(browser: WebDriver, page: Path) -> list[str]:
    """Console errors, broken images and unresolved links of the page just opened."""
    _load_every_image(browser)
    found = [f"console: {entry['message']}" for entry in browser.get_log("browser")
             if entry["level"] in ("SEVERE", "ERROR")]
    broken = browser.execute_script(
        "return Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))"
        ".map(i => i.getAttribute('src'));")
    found += [f"image does not load: {src}" for src in broken]
    for href in browser.execute_script(
            "return Array.from(document.querySelectorAll('a[href]')).map(a => a.href);"):
        target = urlparse(href)
        if target.scheme != "file":
            found.append(f"link leaves the site: {href}")
        elif not Path(unquote(target.path)).exists():
            found.append(f"link to nothing: {href}")
    return [f"{page.name}: {line}" for line in found]


def _pages(folder: Path) -> list[Path]:
    pages = sorted(folder.glob("*.html"))
    assert folder / "index.html" in pages and len(pages) >= 2
    return pages


@pytest.mark.parametrize("which", ["published", "fresh"])
def test_every_page_opens_clean(which: str, browser: WebDriver, fresh_site: Path) -> None:
    folder = REPO / "leaderboard" if which == "published" else fresh_site
    problems = []
    for page in _pages(folder):
        _open(browser, page)
        assert browser.title, page
        problems += _problems(browser, page)
    assert problems == []
    _open(browser, folder / "index.html")
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    assert browser.save_screenshot(str(ARTIFACTS / f"site-overview-{which}.png"))


def _column(browser: WebDriver, table: str, index: int) -> list[float]:
    cells = browser.find_elements(By.CSS_SELECTOR, f"{table} tbody tr td:nth-child({index})")
    return [float(cell.get_attribute("data-sort") or "nan") for cell in cells]


def test_a_click_and_enter_sort_a_scenario_table(browser: WebDriver, fresh_site: Path) -> None:
    _open(browser, fresh_site / "site_check.html")
    headers = browser.find_elements(By.CSS_SELECTOR, "table.results thead th")
    titles = [h.text for h in headers]
    column = titles.index("test median") + 1
    before = _column(browser, "table.results", column)
    assert len(before) == 9 and before != sorted(before)  # rows come in condition order
    headers[column - 1].click()
    ascending = _column(browser, "table.results", column)
    assert ascending == sorted(before)
    assert headers[column - 1].get_attribute("aria-sort") == "ascending"
    headers[column - 1].send_keys(Keys.ENTER)  # focusable, and Enter sorts too
    assert _column(browser, "table.results", column) == sorted(before, reverse=True)
    assert headers[column - 1].get_attribute("aria-sort") == "descending"


def test_the_overview_ranks_and_maps_the_controllers(browser: WebDriver,
                                                     fresh_site: Path) -> None:
    _open(browser, fresh_site / "index.html")
    cards = browser.find_elements(By.CSS_SELECTOR, "#ranking article.card")
    assert [c.find_element(By.TAG_NAME, "h3").text for c in cards] == ["clean", "blur 4",
                                                                       "tilt 2"]
    for card in cards:
        scores = [float(td.get_attribute("data-sort"))
                  for td in card.find_elements(By.CSS_SELECTOR, "tbody tr td:nth-child(3)")]
        assert len(scores) == 3 and scores == sorted(scores)
        best = card.find_element(By.CSS_SELECTOR, "tbody tr th").text
        assert best == "correlation"  # the matcher beats a random policy on every insult
    heat_rows = browser.find_elements(By.CSS_SELECTOR, "table.heat tbody tr")
    assert len(heat_rows) == 3
    assert browser.find_element(By.CSS_SELECTOR, "#aggregates img").get_attribute("src")
    improvement = browser.find_elements(By.CSS_SELECTOR, "table.improvement tbody tr")
    assert len(improvement) == 3


def test_nothing_overflows_a_phone(browser: WebDriver, fresh_site: Path) -> None:
    browser.set_window_size(390, 844)
    try:
        for page in _pages(fresh_site):
            _open(browser, page)
            overflow = browser.execute_script(
                "return document.documentElement.scrollWidth - window.innerWidth;")
            assert overflow <= 1, page.name
    finally:
        browser.set_window_size(1280, 1000)
