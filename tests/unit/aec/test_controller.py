"""The AEC controller: its parameters, a step, save/load, freezing, the bases image."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from pydantic import ValidationError

from vbench._engine import startfiles
from vbench.api import (
    PAPER_ACTIONS_DEG,
    ComponentError,
    ControllerContext,
    StereoFrame,
)
from vbench.testing import Viewer
from vbench_aec import AEC, AECParams
from vbench_aec.commands import STATE_FILE, draw_figures
from vbench_planar import PlanarBackend


def context(seed: int, index: int = 0) -> ControllerContext:
    sequence = np.random.SeedSequence(seed)
    return ControllerContext(np.random.default_rng(sequence), sequence, seed_index=index)


def frames(natural, count: int, seed: int = 0) -> list[tuple[StereoFrame, bool]]:  # type: ignore[no-untyped-def]
    """A fixed list of frames from stimuli at random depths and vergences."""
    backend = PlanarBackend()
    eyes = Viewer(backend, (128, 128))
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        if i % 10 == 0:
            backend.set_stimulus(natural.textures[int(rng.integers(len(natural)))],
                                 float(rng.uniform(0.5, 2.0)))
        backend.set_vergence(float(rng.uniform(1, 16)))
        out.append((eyes.observe(), i % 10 == 0))
    return out


def test_defaults_are_the_papers() -> None:
    params = AECParams()
    assert (params.bases, params.pursuit_steps, params.patch_size) == (288, 10, 8)
    assert (params.coarse_window, params.coarse_levels, params.fine_window) == (128, 3, 72)
    assert (params.critic_rate, params.natural_rate, params.actor_rate) == (0.4, 0.4, 0.4)
    assert (params.xi, params.weight_decay, params.average_reward_rate) == (0.3, 0.01,
                                                                                 0.01)
    aec = AEC(params, context(0))
    assert aec.observation_size == (128, 128)
    assert [s.patches for s in aec.scales] == [81, 81]
    assert tuple(aec.actions) == PAPER_ACTIONS_DEG


def test_parameters_are_validated() -> None:
    with pytest.raises(ValidationError, match="smaller than a patch"):
        AECParams(coarse_window=32, coarse_levels=3)
    with pytest.raises(ValidationError, match="does not tile"):
        AECParams(fine_stride=7)
    with pytest.raises(ValidationError):
        AECParams(basis_rate=-1)
    with pytest.raises(ValidationError, match="pursuit_steps"):
        AECParams(bases=4, pursuit_steps=5)
    assert startfiles.missing(AECParams(init_state="/nope"), 5) == [("init_state", "/nope")]


def test_a_step_returns_an_action_and_reports_both_errors(natural) -> None:  # type: ignore[no-untyped-def]
    aec = AEC(AECParams(), context(1))
    for frame, new in frames(natural, 12):
        change = aec.act(frame, new)
        assert change in PAPER_ACTIONS_DEG
        info = aec.diagnostics()
        assert 0.0 < info["error_coarse"] < 1.0 and 0.0 < info["error_fine"] < 1.0


def run(aec: AEC, stream) -> list[float]:  # type: ignore[no-untyped-def]
    return [aec.act(frame, new) for frame, new in stream]


def test_save_and_load_give_identical_subsequent_actions(natural, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    stream = frames(natural, 260)
    trained = AEC(AECParams(), context(2))
    run(trained, stream[:200])
    trained.save_state(tmp_path / "state")
    restored = AEC(AECParams(), context(99))
    restored.load_state(tmp_path / "state")
    for name in ("theta", "critic", "advantage"):
        np.testing.assert_array_equal(getattr(restored.learner, name),
                                      getattr(trained.learner, name))
    trained.rng = np.random.default_rng(7)
    restored.rng = np.random.default_rng(7)
    trained.learner.forget()
    assert run(trained, stream[200:]) == run(restored, stream[200:])  # learning goes on too
    for mine, theirs in zip(trained.coders, restored.coders, strict=True):
        np.testing.assert_array_equal(mine.dictionary, theirs.dictionary)


def test_init_state_loads_per_seed_and_bad_states_are_clear_errors(natural,  # type: ignore[no-untyped-def]
                                                                   tmp_path: Path) -> None:
    AEC(AECParams(), context(3)).save_state(tmp_path / "seed1.npz")
    per_seed = AECParams(init_state=str(tmp_path / "seed{seed}.npz"))
    loaded = AEC(startfiles.for_seed(per_seed, 1), context(4, index=1))
    assert loaded.coders[0].dictionary.shape == (288, 128)
    assert startfiles.missing(per_seed, 3) == [("init_state", str(tmp_path / "seed0.npz")),
                                               ("init_state", str(tmp_path / "seed2.npz"))]
    with pytest.raises(ComponentError, match="state file not found"):
        AEC(startfiles.for_seed(per_seed, 2), context(4, index=2))
    (tmp_path / "junk").write_bytes(b"junk")
    with pytest.raises(ComponentError, match="cannot read state file"):
        AEC(AECParams(init_state=str(tmp_path / "junk")), context(4))
    with pytest.raises(ComponentError, match="does not fit"):
        AEC(AECParams(bases=100, init_state=str(tmp_path / "seed1.npz")), context(4))


def test_a_rebuild_for_a_stored_state_does_not_need_the_initial_one(tmp_path: Path) -> None:
    missing = str(tmp_path / "moved" / "controller_state")
    params = AECParams.model_validate({"init_state": missing})  # checked by the core, later
    assert startfiles.missing(params, 1) == [("init_state", missing)]
    rebuilt = AEC(startfiles.without_start(params), context(4))
    assert rebuilt.coders[0].dictionary.shape == (288, 128)  # started afresh, nothing loaded
    with pytest.raises(ComponentError, match="state file not found"):
        AEC(params, context(4))


def test_frozen_bases_and_testing_leave_what_they_should(natural) -> None:  # type: ignore[no-untyped-def]
    stream = frames(natural, 30)
    frozen = AEC(AECParams(freeze_bases=True), context(5))
    bases = [c.dictionary.copy() for c in frozen.coders]
    theta = frozen.learner.theta.copy()
    run(frozen, stream)
    assert all(np.array_equal(c.dictionary, b) for c, b in zip(frozen.coders, bases,
                                                               strict=True))
    assert not np.array_equal(frozen.learner.theta, theta)
    tester = AEC(AECParams(), context(6))
    tester.set_training(False)
    bases = [c.dictionary.copy() for c in tester.coders]
    theta = tester.learner.theta.copy()
    first = run(tester, stream)
    assert all(np.array_equal(c.dictionary, b) for c, b in zip(tester.coders, bases,
                                                               strict=True))
    np.testing.assert_array_equal(tester.learner.theta, theta)
    assert first == run(tester, stream)  # greedy and frozen: the same actions again


def test_the_summary_reports_each_scales_basis_tuning() -> None:
    summary = AEC(AECParams(), context(7)).summary()
    shares = {f"{scale}_{key}" for scale in ("coarse", "fine")
              for key in ("binocular", "matched", "oriented", "shifted", "vshifted")}
    assert shares <= set(summary) <= shares | {"coarse_rotation_deg", "fine_rotation_deg"}
    assert all(0.0 <= summary[key] <= 1.0 for key in shares)
    assert all(-90.0 <= summary[key] < 90.0 for key in set(summary) - shares)
    assert summary["fine_matched"] == 0.0 and summary["coarse_oriented"] == 0.0  # noise
    assert summary["fine_vshifted"] == 0.0


def test_a_run_stores_the_tuning_and_the_figures_come_from_its_state(tmp_path: Path) -> None:
    aec = AEC(AECParams(), context(7))
    (tuning_data,) = aec.artifacts(tmp_path)
    aec.save_state(tmp_path / STATE_FILE)
    path, tuning_figure = draw_figures(tmp_path / STATE_FILE, tmp_path / "figures")
    assert tuning_figure.name == "bases_tuning.png" and tuning_figure.stat().st_size > 0
    summary = json.loads(tuning_data.read_text())
    assert set(summary) == {"coarse", "fine"}
    assert summary["fine"]["bases"] == 288 and summary["fine"]["matched"] == 0.0  # noise
    with Image.open(path) as image:
        assert image.width > 2 * image.height / 2 and image.mode == "L"
        pixels = np.asarray(image)
    assert pixels.std() > 10


def test_a_probe_reports_errors_and_commands_and_changes_nothing(natural) -> None:  # type: ignore[no-untyped-def]
    stream = frames(natural, 60)
    probed, twin = AEC(AECParams(), context(5)), AEC(AECParams(), context(5))
    run(probed, stream[:40])
    run(twin, stream[:40])
    for frame, _ in stream[40:50]:
        info = probed.probe(frame)
        assert set(info) == {"error_coarse", "error_fine", "command_deg", "policy_mean_deg"}
        assert 0.0 < info["error_coarse"] < 1.0 and 0.0 < info["error_fine"] < 1.0
        assert info["command_deg"] in PAPER_ACTIONS_DEG
        assert -8.0 <= info["policy_mean_deg"] <= 8.0
    assert run(probed, stream[40:]) == run(twin, stream[40:])  # learning went on unchanged
    for mine, theirs in zip(probed.coders, twin.coders, strict=True):
        assert np.array_equal(mine.dictionary, theirs.dictionary)
