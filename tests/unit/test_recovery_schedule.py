"""Insult schedules: offsets, ramps, their validation, job keys and what the loop sees."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from support import write_scenario

from vbench._engine.jobs import JobOrigin, JobResult
from vbench._engine.observation import Eyes, ScheduledPerturbation
from vbench._engine.protocol import make_schedule, run_phase
from vbench._engine.results import ResultStore
from vbench._engine.scenario import load_scenario
from vbench._engine.schedules import InsultSchedule, change_points
from vbench._engine.schema import EvalConfig, RampConfig, TrainConfig
from vbench._engine.stored_run import stored_job
from vbench._host.plugins import Registry
from vbench.api import Controller, Perturbation, StereoFrame
from vbench.errors import ScenarioError
from vbench_perturbations import CameraRotation
from vbench_planar import PlanarBackend

BASE = """
[scenario]
name = "t"

[protocol.train]
iterations = 1000

[protocol.test]
iterations = 100

[[controllers]]
name = "random"
"""


def load(tmp_path: Path, registry: Registry, text: str, *overrides: str):  # type: ignore[no-untyped-def]
    return load_scenario(write_scenario(tmp_path, text), registry, overrides)


def error_of(tmp_path: Path, registry: Registry, text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        load(tmp_path, registry, text)
    return str(info.value)


def insult(body: str) -> str:
    return BASE + '\n[[perturbations]]\nname = "tilt"\n' + body + "\n"


# --- the ramp's values ---------------------------------------------------------------------

def test_a_ramp_is_linear_between_its_iterations_and_flat_outside() -> None:
    ramp = RampConfig(param="angle", values=(1.0, 5.0), iterations=(100, 300))
    assert [ramp.value_at(i) for i in (0, 100, 150, 200, 299, 300, 10**6)] == [
        1.0, 1.0, 2.0, 3.0, pytest.approx(4.98), 5.0, 5.0]
    assert ramp.value_at(None) == 5.0  # the test: the end value


def test_change_points_cover_onsets_offsets_and_each_stimulus_of_a_ramp() -> None:
    ramp = RampConfig(param="angle", values=(0.0, 1.0), iterations=(15, 42))
    assert change_points([InsultSchedule(5, 70), InsultSchedule(0, None, ramp)], 10, 100) == {
        0, 5, 70, 20, 30, 40, 50}
    assert change_points([InsultSchedule(0), InsultSchedule(200)], 10, 100) == {0}


# --- validation ----------------------------------------------------------------------------

def test_schedules_validate_and_name_their_keys(tmp_path: Path, registry: Registry) -> None:
    cases = {
        "onset = 100\noffset = 100\nparams = { angle = 2.0 }":
            "perturbations.0.offset: 100 must come after the onset (100)",
        "offset = 1001\nparams = { angle = 2.0 }":
            "perturbations.0.offset: 1001 is after the end of training (1000 iterations)",
        'ramp = { param = "angle", values = [0, 4], iterations = [500, 100] }':
            "perturbations.0.ramp.iterations: must satisfy 0 <= from < to, got [500, 100]",
        'ramp = { param = "angle", values = [0, 4], iterations = [0, 2000] }':
            "perturbations.0.ramp.iterations: the ramp ends at 2000, after the end of training",
        'ramp = { param = "sigma", values = [0, 4], iterations = [0, 100] }':
            "perturbations.0.ramp.param: 'sigma' is not a parameter of this perturbation "
            "(it has: angle)",
        'ramp = { param = "angle", values = [0, 60], iterations = [0, 100] }':
            "perturbations.0.ramp.values.1: Input should be less than or equal to 45",
        'params = { angle = 1.0 }\nramp = { param = "angle", values = [0, 4], '
        'iterations = [0, 100] }':
            "perturbations.0.params.angle: set by perturbations.0.ramp; leave it out",
        'ramp = { param = "angle", values = [0, 4], iterations = [0, 100], step = 3 }':
            "perturbations.0.ramp.step: unknown key",
    }
    for body, expected in cases.items():
        assert expected in error_of(tmp_path, registry, insult(body)), body


def test_a_schedule_needs_training(tmp_path: Path, registry: Registry) -> None:
    text = insult("offset = 500\nparams = { angle = 2.0 }").replace(
        "[protocol.train]\n", "[protocol.train]\nenabled = false\n")
    assert ("perturbations.0.offset: has no effect without training"
            in error_of(tmp_path, registry, text))


def test_a_ramp_of_an_integer_parameter_is_rounded() -> None:
    from vbench._engine.schedules import ramped
    from vbench.api import Params

    class Counted(Params):
        count: int = 1

    ramp = RampConfig(param="count", values=(0.0, 3.0), iterations=(0, 10))
    assert ramped(Counted(), ramp, ramp.value_at(5)).count == 2  # type: ignore[attr-defined]


# --- job keys and the store ----------------------------------------------------------------

def test_new_keys_stay_out_of_the_canonical_form_until_set(tmp_path: Path,
                                                           registry: Registry) -> None:
    """In a version-1 key; version 2 names them always."""
    plain = load(tmp_path, registry, insult("onset = 100\nparams = { angle = 2.0 }")).jobs(1)[0]
    assert set(plain.canonical()["perturbations"][0]) == {"name", "params", "onset"}
    clean = load(tmp_path, registry, insult("onset = 100\nparams = { angle = 2.0 }")).jobs()[0]
    assert clean.canonical()["perturbations"][0]["offset"] is None
    off = load(tmp_path, registry, insult("onset = 100\noffset = 500\nparams = { angle = 2.0 }")
               ).jobs(1)[0]
    assert off.canonical()["perturbations"][0]["offset"] == 500 and off.key != plain.key
    ramp = load(tmp_path, registry, insult(
        'ramp = { param = "angle", values = [0, 2], iterations = [0, 800] }')).jobs(1)[0]
    stored = ramp.canonical()["perturbations"][0]
    assert stored["params"] == {"angle": 2.0}  # the end value, so the plugin validates
    assert stored["ramp"] == {"param": "angle", "values": [0.0, 2.0], "iterations": [0, 800]}
    assert ramp.key not in (plain.key, off.key)


def test_stored_schedules_read_back_to_the_same_job(tmp_path: Path, registry: Registry) -> None:
    text = insult('onset = 100\noffset = 600\n'
                  'ramp = { param = "angle", values = [1, 3], iterations = [100, 500] }')
    jobs = [load(tmp_path, registry, text).jobs()[0],
            load(tmp_path, registry, insult("onset = 100\nparams = { angle = 2.0 }")).jobs()[0]]
    with ResultStore(tmp_path / "r.db") as store:
        for job in jobs:
            store.record_finished(job, JobResult({"ame_final": 1.0}, {}),
                                  JobOrigin("x.toml", None))
        runs = {run.job_key: run for run in store.runs()}
    for job in jobs:
        back = stored_job(runs[job.key], registry)
        assert back == job and back.key == job.key


# --- what the eyes and the loop see --------------------------------------------------------

class Still(Controller):
    observation_size = (16, 16)

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        return 0.0


def test_an_offset_removes_the_insult_in_training_and_in_the_test(natural) -> None:  # type: ignore[no-untyped-def]
    backend = PlanarBackend()
    pan = CameraRotation(backend.camera, pan_deg=3.0)
    eyes = Eyes(backend, [ScheduledPerturbation("pan", pan, InsultSchedule(25, 62))], (16, 16))
    schedule = make_schedule(TrainConfig(iterations=100), len(natural), np.random.default_rng(2))
    record = run_phase(backend, eyes, Still(), natural, schedule, training=True)
    shift = record.raw_errors - record.errors  # target - alpha*: the pan's share
    np.testing.assert_allclose(shift[:25], 0.0, atol=1e-5)
    assert np.all(shift[25:62] == pytest.approx(3.0, abs=0.02))
    np.testing.assert_allclose(shift[62:], 0.0, atol=1e-5)
    test = run_phase(backend, eyes, Still(), natural, make_schedule(
        EvalConfig(iterations=20), len(natural), np.random.default_rng(3)), training=False)
    np.testing.assert_allclose(test.raw_errors - test.errors, 0.0, atol=1e-5)


def test_a_ramp_rebuilds_the_insult_once_per_stimulus(natural) -> None:  # type: ignore[no-untyped-def]
    backend = PlanarBackend()
    built: list[float] = []

    def rebuild(value: float) -> Perturbation:
        built.append(value)
        return CameraRotation(backend.camera, pan_deg=value)

    ramp = RampConfig(param="angle", values=(0.0, 4.0), iterations=(20, 100))
    item = ScheduledPerturbation("pan", rebuild(4.0), InsultSchedule(ramp=ramp),
                                 rebuild=rebuild)
    built.clear()
    eyes = Eyes(backend, [item], (16, 16))
    schedule = make_schedule(TrainConfig(iterations=150), len(natural), np.random.default_rng(2))
    record = run_phase(backend, eyes, Still(), natural, schedule, training=True)
    expected = [ramp.value_at(10 * s) for s in range(15)]  # one value per stimulus
    assert built == [v for i, v in enumerate(expected) if i == 0 or v != expected[i - 1]]
    shift = (record.raw_errors - record.errors).reshape(15, 10)
    for stimulus, value in enumerate(expected):
        assert np.all(shift[stimulus] == pytest.approx(value, abs=0.02)), stimulus
    test = run_phase(backend, eyes, Still(), natural, make_schedule(
        EvalConfig(iterations=20), len(natural), np.random.default_rng(3)), training=False)
    assert np.all((test.raw_errors - test.errors) == pytest.approx(4.0, abs=0.02))
