"""Helpers shared by the tests: image registration and scenario files."""

from __future__ import annotations

import importlib.util
import itertools
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vbench import hookimpl
from vbench.api import (
    ControllerRegistrar,
    JobOutcome,
    JobReporter,
    NoParams,
    Texture,
    TextureSet,
    TextureSetContext,
    TextureSetRegistrar,
)
from vbench.imaging import smooth_noise

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = REPO / "scenarios"


def normalised(patch: np.ndarray) -> np.ndarray:
    centred = patch - patch.mean()
    return centred / (np.linalg.norm(centred) + 1e-12)


def ncc(a: np.ndarray, b: np.ndarray) -> float:
    """Zero-mean normalised correlation of two equal-shape patches."""
    return float(np.sum(normalised(a) * normalised(b)))


def measure_shift(reference: np.ndarray, moved: np.ndarray, size: int = 32, search: int = 12,
                  axis: int = 1) -> tuple[float, float]:
    """The sub-pixel shift d (along ``axis``) such that moved(x + d) ~ reference(x) at the
    centre, found by normalised correlation over integer shifts and a parabola fit.

    Returns (shift, peak correlation).
    """
    rows, cols = reference.shape
    cy, cx = rows // 2, cols // 2
    half = size // 2
    ref = reference[cy - half:cy + half, cx - half:cx + half]
    scores = []
    for d in range(-search, search + 1):
        dy, dx = (d, 0) if axis == 0 else (0, d)
        window = moved[cy - half + dy:cy + half + dy, cx - half + dx:cx + half + dx]
        scores.append(ncc(ref, window))
    values = np.array(scores)
    best = int(np.argmax(values))
    offset = 0.0
    if 0 < best < len(values) - 1:
        a, b, c = values[best - 1], values[best], values[best + 1]
        offset = 0.5 * (a - c) / (a - 2 * b + c)
    return best - search + offset, float(values[best])


def write_scenario(folder: Path, text: str, name: str = "scenario.toml") -> Path:
    path = folder / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def random_texture(size: int = 256, seed: int = 0, smooth: int = 2) -> np.ndarray:
    """A random, slightly smoothed texture in [0, 1] (float32, square)."""
    return smooth_noise(size, seed, smooth)


def controller_plugin(plugin: str, **factories: Callable[..., Any]) -> object:
    """An in-process plugin object that registers each ``name=factory`` as a controller."""

    class Plugin:
        __name__ = plugin

        @staticmethod
        @hookimpl
        def vbench_register_controllers(register: ControllerRegistrar) -> None:
            for name, factory in factories.items():
                register(name, factory, params=NoParams)

    return Plugin()


def texture_set_plugin(plugin: str, name: str, count: int = 2) -> object:
    """An in-process plugin object that registers texture set ``name``: ``count`` textures
    of smooth noise, 256 px."""

    def textures(params: NoParams, context: TextureSetContext) -> TextureSet:
        return TextureSet(name, tuple(Texture(f"{name}/{index}", random_texture(256, index))
                                      for index in range(count)), source="tests")

    class Plugin:
        __name__ = plugin

        @staticmethod
        @hookimpl
        def vbench_register_texture_sets(register: TextureSetRegistrar) -> None:
            register(name, textures, params=NoParams)

    return Plugin()


@dataclass(frozen=True)
class ScriptedJob:
    """A job for executor tests: sleeps, then returns its value doubled, unless it is told
    to kill its own process at some point (``die``: "start", "after-progress", "kill")."""

    key: str
    value: int
    sleep_s: float = 0.0
    die: str | None = None
    attempts: str = ""  # a folder where each attempt leaves a file with its worker's pid


def run_scripted_job(job: ScriptedJob, reporter: JobReporter) -> JobOutcome:
    """Module level, so spawned workers can unpickle it."""
    if job.attempts:
        folder = Path(job.attempts)
        index = len(list(folder.glob(f"{job.key}.*")))
        (folder / f"{job.key}.{index}").write_text(str(os.getpid()))  # who ran it
    if job.die == "start":
        os._exit(7)
    try:
        reporter("scripted", 0, 1)
        if job.die == "after-progress":
            os._exit(9)
        time.sleep(job.sleep_s)
        if job.die == "kill":
            os.kill(os.getpid(), signal.SIGKILL)
        reporter("scripted", 1, 1)
        return JobOutcome(job.key, result=2 * job.value)
    finally:  # what a backend's close() does: stop the robot's eyes, say
        if job.attempts:
            (Path(job.attempts) / f"closed-{job.key}").touch()


def catch_sigint() -> None:
    """In a child before exec: take Ctrl-C even if the tests run where SIGINT is ignored (a
    shell starts a background job so, and children inherit the ignoring)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def require(module: str, extra: str) -> None:
    """Skip the calling test module (or test) unless ``module`` is installed, naming the
    extra that brings it. Looked up, not imported: importing mujoco before its plugin
    chose the GL platform would break its rendering."""
    if importlib.util.find_spec(module) is None:
        pytest.skip(f"needs the extra [{extra}]: pip install -e '.[{extra}]'",
                    allow_module_level=True)


AEC_CONTROL_STATE = REPO / "results" / "artifacts" / "control" / "default" / "aec" / "seed0" \
    / "controller_state"
AEC_TRAINING = """
[scenario]
name = "robot_aec"
seeds = 1
seed = 2013

[protocol.train]
iterations = 6000

[protocol.test]
enabled = false

[[controllers]]
name = "aec"
"""


def aec_start_state(tmp_path: Path) -> tuple[Path, str]:
    """A folder holding seed0/controller_state for the robot scenarios' AEC, and where it came
    from: the control scenario's learned state if this checkout has it, else 6,000
    iterations of training on planar here (a fresh clone, CI)."""
    states = tmp_path / "states"
    (states / "seed0").mkdir(parents=True)
    if AEC_CONTROL_STATE.is_file():
        shutil.copy(AEC_CONTROL_STATE, states / "seed0" / "controller_state")
        return states, "the control scenario's learned state (seed 0)"
    db = tmp_path / "train" / "r.db"
    scenario = write_scenario(tmp_path, AEC_TRAINING, "train.toml")
    result = subprocess.run([sys.executable, "-m", "vbench", "run", str(scenario), "--db",
                             str(db), "--no-progress"], capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    trained = db.parent / "artifacts" / "robot_aec" / "default" / "aec" / "seed0"
    shutil.copy(trained / "controller_state", states / "seed0" / "controller_state")
    return states, "6,000 iterations of training on planar (no control state here)"


def runs_by_status(db: Path, scenario: str) -> dict[str, list[Any]]:
    """The runs of ``scenario`` in ``db`` by status (``finished`` and ``failed`` always)."""
    from vbench._engine.results import ResultStore

    with ResultStore(db) as store:
        out: dict[str, list[Any]] = {"finished": [], "failed": []}
        for run in store.runs(scenario=scenario):
            out.setdefault(run.status, []).append(run)
        return out


def images_follow_the_vergence(backend: Any, texture: Any) -> None:
    """At the target a robot backend's eyes' centres agree; 2 deg off they do not."""
    backend.set_stimulus(texture, 1.0)
    box = backend.camera.central_box(64, 64)

    def mismatch(vergence: float) -> float:
        backend.set_vergence(vergence)
        return float(np.abs(backend.render("left", box) - backend.render("right", box)).mean())

    target = backend.target_vergence_deg()
    assert mismatch(target) < 0.5 * mismatch(target + 2.0)


def robot_matches_planar(db: Path, scenario: str, via: str, label: str, iterations: int,
                         tolerance_deg: float) -> None:
    """A robot scenario's AEC and correlation jobs through condition ``via`` (``label``:
    the middleware's name) have test medians within ``tolerance_deg`` of ``direct``'s."""
    from vbench._engine.results import ResultStore

    with ResultStore(db) as store:
        runs = {(run.condition, run.controller): run for run in store.runs(scenario=scenario)}
        errors = {key: store.series(run.id, "test/error") for key, run in runs.items()}
    assert set(runs) == {(c, k) for c in (via, "direct") for k in ("aec", "correlation")}
    assert all(run.status == "finished" for run in runs.values())
    for controller in ("aec", "correlation"):
        robot, direct = runs[via, controller], runs["direct", controller]
        through, plain = robot.metrics["test_median"], direct.metrics["test_median"]
        assert robot.duration_s is not None and direct.duration_s is not None
        print(f"{controller}: test median {through:.4f} deg through {label}, {plain:.4f} deg "
              f"on planar (difference {through - plain:+.4f}); "
              f"{iterations / robot.duration_s:.1f} iterations/s through {label} "
              f"({robot.duration_s:.1f} s), {iterations / direct.duration_s:.0f} directly")
        apart = np.abs(errors[via, controller] - errors["direct", controller])
        print(f"  per iteration: the errors differ by {float(apart.max()):.4f} deg at most, "
              f"{float(np.mean(apart > 1e-3)):.0%} of iterations by more than 0.001 deg")
        assert abs(through - plain) <= tolerance_deg, (controller, through, plain)


def protocol_step(backend: Any, controller: Any, textures: Any) -> tuple[Any, Callable[[], None]]:
    """``controller``'s eyes on ``backend`` and one training iteration as ``run_phase``
    runs it, through the same protocol stepper: the training protocol's stimuli (a new
    texture, depth and whole-degree vergence every 10 steps), drawn on without end. For
    the benchmarks."""
    from vbench._engine.observation import Eyes
    from vbench._engine.schema import TrainConfig
    from vbench._engine.stepper import ProtocolStepper
    from vbench._engine.stimuli import StimulusStream

    eyes = Eyes(backend, [], controller.observation_size)
    stream = StimulusStream.drawn(TrainConfig(iterations=10_000), textures,
                                  np.random.default_rng(1))
    stepper = ProtocolStepper(backend, eyes, stream, training=True)
    counter = itertools.count()

    def step() -> None:
        moved = stepper.begin(next(counter))
        stepper.command(float(controller.act(stepper.observe(), moved.new_stimulus)))
    return eyes, step
