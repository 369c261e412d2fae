"""A real robot's stimulus: a fixed scene at a measured depth, or an operator who places it.

The cameras are the sim's (its stimulus port is not used: it shows no texture). The
operator's answers come from a scripted stdin. Also: scenarios/icub_fig8.toml (the
paper's Fig. 8 on a real iCub) validates, with no robot here.
"""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from icub_rig import Sim, YarpNetwork, vbench
from support import SCENARIOS, random_texture, write_scenario

from vbench._engine.results import ResultStore
from vbench.api import ComponentError, Texture
from vbench_icub.backend import IcubBackend
from vbench_icub.params import IcubParams

BOARD = Texture("board", random_texture(64, seed=5))
POSTER = Texture("poster", random_texture(64, seed=6))


def test_a_fixed_scene_is_scored_at_its_measured_depth(shared_sim: Sim,
                                                       in_network: Any) -> None:
    icub = IcubBackend(IcubParams(stimulus="fixed", depth_m=1.25, speed_deg_s=100.0,
                                  timeout_s=5.0))
    try:
        icub.set_stimulus(BOARD, 0.6)  # the protocol's depth is not the scene's
        assert icub.depth_m == pytest.approx(1.25)
        assert icub.target_vergence_deg() == pytest.approx(
            icub.camera.target_vergence_deg(1.25))
        assert icub.set_vergence(4.0) == pytest.approx(4.0)
        assert icub.render("left", icub.camera.sensor).shape == (240, 320)
    finally:
        icub.close()
    with pytest.raises(ValueError, match="depth_m"):
        IcubParams(stimulus="fixed")
    with pytest.raises(ValueError, match="depth_m"):
        IcubParams(depth_m=1.0)


def test_the_operator_places_each_stimulus(shared_sim: Sim, in_network: Any,
                                           monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n1.25\nfar\n0.7\n"))
    icub = IcubBackend(IcubParams(stimulus="operator", speed_deg_s=100.0, timeout_s=5.0))
    try:
        icub.set_stimulus(BOARD, 0.8)  # Enter: placed where asked
        assert icub.depth_m == pytest.approx(0.8)
        assert icub.set_vergence(5.0) == pytest.approx(5.0)
        icub.set_stimulus(BOARD, 0.8)  # already there: not asked again
        icub.set_stimulus(POSTER, 1.2)  # the operator measured 1.25 m
        assert icub.depth_m == pytest.approx(1.25)
        icub.set_stimulus(BOARD, 0.9)  # "far" is no depth: asked again, 0.7
        assert icub.depth_m == pytest.approx(0.7)
        prompts = capsys.readouterr().err
        assert prompts.count("[icub operator] stimulus") == 4  # the third asked twice
        assert prompts.count("stimulus 3: place the texture 'board' at 0.900 m") == 2
        assert "stimulus 1: place the texture 'board' at 0.800 m" in prompts
        assert "stimulus 2: place the texture 'poster' at 1.200 m" in prompts
        assert "'far' is not a depth in metres" in prompts
        with pytest.raises(ComponentError, match="operator: no answer"):
            icub.set_stimulus(POSTER, 1.5)  # stdin is over
        with pytest.raises(ComponentError, match="no further motion"):
            icub.set_vergence(6.0)
    finally:
        icub.close()


OPERATOR_RUN = """
[scenario]
name = "icub_operator"
seeds = 1
seed = 3

[backend]
name = "icub"
params = { stimulus = "operator", speed_deg_s = 100.0, timeout_s = 5.0 }

[protocol.train]
enabled = false

[protocol.test]
iterations = 30
texture_period = 10

[[controllers]]
name = "correlation"
"""


def test_a_run_in_operator_mode_waits_for_the_operator(
        shared_sim: Sim, yarp_network: YarpNetwork, tmp_path: Path) -> None:
    """`vbench run`, the answers piped in: three stimuli, three prompts; then stop."""
    scenario = write_scenario(tmp_path, OPERATOR_RUN)
    db = tmp_path / "r.db"
    result = subprocess.run(yarp_network.netns.argv(vbench(
        "run", str(scenario), "--db", str(db), "--no-progress", "--jobs", "1")),
        env=yarp_network.env, input="\n1.1\n\n", capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stderr.count("[icub operator] stimulus") == 3, result.stderr
    with ResultStore(db) as store:
        (run,) = store.runs(scenario="icub_operator")
        assert run.status == "finished"
        assert store.series(run.id, "test/error").shape == (30,)
    stopped = subprocess.run(yarp_network.netns.argv(vbench(
        "run", str(scenario), "--db", str(tmp_path / "stop.db"), "--no-progress")),
        env=yarp_network.env, input="stop\n", capture_output=True, text=True, timeout=120)
    assert stopped.returncode == 1
    assert "operator: stopped the run at stimulus 1" in stopped.stderr
    assert "Traceback" not in stopped.stderr


def test_the_fig8_scenario_validates_with_its_training_before_it(tmp_path: Path) -> None:
    """Trained in simulation (the control), tested on the robot: it validates (in a fresh
    folder: the states it starts from come from the control scenario before it)."""
    fig8 = str(SCENARIOS / "icub_fig8.toml")
    result = subprocess.run(vbench("validate", str(SCENARIOS / "control.toml"), fig8),
                            cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = "scenario 'icub_fig8', 5 condition(s), 1 controller(s), 1 seed(s) -> 5 job(s)"
    assert summary in result.stdout and "warning" not in result.stderr, result.stderr
    alone = subprocess.run(vbench("validate", fig8), cwd=tmp_path, capture_output=True,
                           text=True, timeout=120)
    assert alone.returncode == 2 and "control/default/aec/seed0" in alone.stderr
    # with the state in place, and a fixed scene instead of the operator
    state = tmp_path / "results" / "artifacts" / "control" / "default" / "aec" / "seed0"
    state.mkdir(parents=True)
    (state / "controller_state").write_bytes(b"")
    fixed = subprocess.run(vbench("validate", fig8, "--set", "backend.params.stimulus=fixed",
                                  "--set", "backend.params.depth_m=0.9"), cwd=tmp_path,
                           capture_output=True, text=True, timeout=120)
    assert fixed.returncode == 0 and summary in fixed.stdout, fixed.stdout + fixed.stderr
    no_depth = subprocess.run(vbench("validate", fig8, "--set", "backend.params.stimulus=fixed"),
                              cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert no_depth.returncode == 2 and "depth_m" in no_depth.stderr
