"""A third-party plugin package, installed with pip, is discovered with no change to vbench."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from support import write_scenario

DATA = Path(__file__).resolve().parents[1] / "data" / "vbench-example-plugin"

SCENARIO = """
[scenario]
name = "external"
seeds = {seeds}

[protocol.train]
iterations = 400

[protocol.test]
iterations = 100

[[controllers]]
name = "steady"
params = {{ step_deg = 0.5{extra} }}
"""


@pytest.fixture(scope="module")
def plugin_env(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """An environment in which the example plugin is pip-installed (into a target dir)."""
    target = tmp_path_factory.mktemp("site")
    source = tmp_path_factory.mktemp("src") / DATA.name  # pip builds in the source tree
    shutil.copytree(DATA, source, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--no-build-isolation", "--target", str(target), str(source)],
                   check=True, capture_output=True, timeout=300)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(target), env.get("PYTHONPATH")) if p)
    return env


def vbench(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "vbench", *args], capture_output=True,
                          text=True, env=env, timeout=300)


@pytest.mark.slow
def test_the_installed_plugin_is_listed(plugin_env: dict[str, str]) -> None:
    result = vbench(plugin_env, "plugins", "--json")
    assert result.returncode == 0, result.stderr
    described = json.loads(result.stdout)
    example = next(p for p in described["plugins"] if p["name"] == "example")
    assert example["distribution"] == "vbench-example-plugin" and example["version"] == "1.2.3"
    assert [c["name"] for c in example["components"]] == ["steady"]


@pytest.mark.slow
def test_a_scenario_runs_the_controller_it_registers(plugin_env: dict[str, str],
                                                     tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=1, extra=""))
    db = tmp_path / "r.db"
    result = vbench(plugin_env, "run", str(path), "--db", str(db))
    assert result.returncode == 0, result.stderr
    rows = json.loads(vbench(plugin_env, "results", "--db", str(db), "--format", "json").stdout)
    assert [(r["controller"], r["status"]) for r in rows] == [("steady", "finished")]
    assert rows[0]["versions"]["example"] == "vbench-example-plugin 1.2.3"


@pytest.mark.slow
def test_a_worker_killed_by_a_plugin_fails_only_its_job(plugin_env: dict[str, str],
                                                        tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=3, extra=""))
    result = vbench(plugin_env, "run", str(path), "--db", str(tmp_path / "ok.db"),
                    "--jobs", "2", "--set", "controllers.steady.params.die_at=50",
                    "--set", "scenario.seeds=1")
    assert result.returncode == 1
    assert "the worker process running this job died (exit code 3), 2 times" in result.stderr
    assert "Traceback" not in result.stderr
    db = tmp_path / "r.db"
    result = vbench(plugin_env, "run", str(path), "--db", str(db), "--jobs", "2")
    assert result.returncode == 0, result.stderr


def test_without_the_plugin_the_scenario_is_rejected(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO.format(seeds=1, extra=""))
    result = subprocess.run([sys.executable, "-m", "vbench", "validate", str(path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert "controllers.0.name: unknown controller 'steady'" in result.stderr


@pytest.mark.slow
def test_a_job_beside_one_that_kills_its_worker_is_not_blamed(plugin_env: dict[str, str],
                                                               tmp_path: Path) -> None:
    """The random policy's jobs run in the pool beside a controller that kills its worker
    (twice: it is retried once): they all finish; only the killer's job fails."""
    text = SCENARIO.format(seeds=3, extra=", die_at = 120") + '\n[[controllers]]\nname = "random"\n'
    path = write_scenario(tmp_path, text.replace("iterations = 400", "iterations = 4000"))
    db = tmp_path / "r.db"
    result = vbench(plugin_env, "run", str(path), "--db", str(db), "--jobs", "2",
                    "--no-progress")
    assert result.returncode == 1 and "Traceback" not in result.stderr, result.stderr
    from vbench._engine.results import ResultStore

    with ResultStore(db) as store:
        assert {(r.controller, r.status) for r in store.runs()} == {
            ("steady", "failed"), ("random", "finished")}
        assert len(store.runs(status="finished")) == 3
        assert all("died (exit code 3), 2 times" in (r.error or "")
                   for r in store.runs(status="failed"))
