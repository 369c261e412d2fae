"""Scenario files: every validation error path, sweeps, conditions and overrides."""

from __future__ import annotations

import hashlib
import json
import re
import textwrap
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from support import texture_set_plugin, write_scenario

from vbench._engine.scenario import load_scenario
from vbench._host.plugins import Registry, load_registry
from vbench.errors import ScenarioError

BASE = """
[scenario]
name = "t"
seeds = 2

[protocol.train]
iterations = 200

[protocol.test]
iterations = 100

[[controllers]]
name = "random"
"""


def load(tmp_path: Path, registry: Registry, text: str, *overrides: str):  # type: ignore[no-untyped-def]
    return load_scenario(write_scenario(tmp_path, text), registry, overrides)


def error_of(tmp_path: Path, registry: Registry, text: str, *overrides: str) -> str:
    with pytest.raises(ScenarioError) as info:
        load(tmp_path, registry, text, *overrides)
    return str(info.value)


def test_a_valid_scenario_expands_into_jobs(tmp_path: Path, registry: Registry) -> None:
    scenario = load(tmp_path, registry, BASE)
    jobs = scenario.jobs()
    assert scenario.name == "t" and [c.id for c in scenario.conditions] == ["default"]
    assert [(j.condition, j.label, j.seed_index) for j in jobs] == [
        ("default", "random", 0), ("default", "random", 1)]
    assert len({j.key for j in jobs}) == 2
    job = jobs[0]
    assert job.backend.name == "planar"
    assert job.backend.params.focal_px == 257.0  # type: ignore[attr-defined]  # defaults filled
    assert job.protocol.train.ame_window == 500
    assert job.canonical()["backend"]["params"]["focal_px"] == 257.0


def test_job_keys_are_stable_across_loads(tmp_path: Path, registry: Registry) -> None:
    first = [j.key for j in load(tmp_path, registry, BASE).jobs()]
    second = [j.key for j in load(tmp_path, registry, BASE).jobs()]
    changed = [j.key for j in load(tmp_path, registry, BASE,
                                   "protocol.train.iterations=300").jobs()]
    assert first == second
    assert not set(first) & set(changed)


def test_unknown_key_names_file_dotted_key_and_suggestion(tmp_path: Path,
                                                          registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE.replace("iterations = 200",
                                                        "iterations = 200\niteratons = 3"))
    assert "scenario.toml: protocol.train.iteratons: unknown key; did you mean 'iterations'?" \
        in message


def test_unknown_section_is_reported(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE + "\n[protocl]\nx = 1\n")
    assert "protocl: unknown section; did you mean 'protocol'?" in message


def test_plugin_parameters_are_validated_by_the_plugin(tmp_path: Path,
                                                       registry: Registry) -> None:
    text = BASE + '\n[[perturbations]]\nname = "tilt"\nparams = { angel = 2 }\n'
    message = error_of(tmp_path, registry, text)
    assert "perturbations.0.params.angel: unknown key; did you mean 'angle'?" in message
    assert "perturbations.0.params.angle: required key is missing" in message


def test_out_of_range_parameter(tmp_path: Path, registry: Registry) -> None:
    text = BASE + '\n[[perturbations]]\nname = "blur"\nparams = { sigma = -1 }\n'
    message = error_of(tmp_path, registry, text)
    assert "perturbations.0.params.sigma: Input should be greater than 0 (got -1)" in message


def test_unknown_component_gets_a_did_you_mean(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE.replace('name = "random"', 'name = "randon"'))
    assert "controllers.0.name: unknown controller 'randon'; did you mean 'random'?" in message
    message = error_of(tmp_path, registry, BASE + '\n[backend]\nname = "planr"\n')
    assert "backend.name: unknown backend 'planr'; did you mean 'planar'?" in message


def test_all_problems_are_reported_at_once(tmp_path: Path, registry: Registry) -> None:
    text = BASE.replace('name = "random"', 'name = "randon"') + "\n[scenario2]\n"
    message = error_of(tmp_path, registry, text)
    assert "scenario2: unknown section" in message and "unknown controller 'randon'" in message


def test_bad_toml_and_missing_file(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, "[scenario\nname = 1\n")
    assert "scenario.toml: invalid TOML" in message and "line 1" in message
    with pytest.raises(ScenarioError, match=r"nope\.toml: scenario file not found"):
        load_scenario(tmp_path / "nope.toml", registry)


def test_type_errors_and_cross_field_rules(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE.replace("seeds = 2", 'seeds = "two"'))
    assert "scenario.seeds: Input should be a valid integer" in message
    message = error_of(tmp_path, registry, BASE, "protocol.train.texture_period=15")
    assert "texture_period (15) must be a multiple of stimulus_period (10)" in message
    message = error_of(tmp_path, registry, BASE, "protocol.train.depth_range=[2.0, 0.5]")
    assert "depth_range must satisfy 0 < min <= max" in message
    message = error_of(tmp_path, registry, BASE.replace("[[controllers]]", ""))
    assert "controllers" in message


def test_missing_required_keys(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, "[scenario]\nname = 'x'\n")
    assert "controllers: required key is missing" in message
    message = error_of(tmp_path, registry, BASE + "\n[[perturbations]]\nparams = {}\n")
    assert "perturbations.0.name: required key is missing" in message


def test_duplicate_controller_labels(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE + '\n[[controllers]]\nname = "random"\n')
    assert "two controllers are labelled 'random'" in message
    scenario = load(tmp_path, registry, BASE + '\n[[controllers]]\nname = "random"\n'
                                               'label = "random-b"\n')
    assert {j.label for j in scenario.jobs()} == {"random", "random-b"}


def test_onset_must_fall_inside_training(tmp_path: Path, registry: Registry) -> None:
    text = BASE + '\n[[perturbations]]\nname = "blur"\nonset = 500\nparams = { sigma = 2 }\n'
    assert "perturbations.0.onset: 500 is not before the end of training" in error_of(
        tmp_path, registry, text)


def test_texture_sets_are_checked(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE, f"textures.train=folder:{tmp_path}/none")
    assert "textures.train: texture folder not found" in message
    message = error_of(tmp_path, registry, BASE, "textures.test=natural-hold")
    assert "unknown texture set 'natural-hold'; did you mean 'natural-holdout'?" in message


#: A noise background and a box textured by set TEXTURES, on mujoco (validated, not built).
SCENE = BASE + """
[backend]
name = "mujoco"
params.scene.objects = [
  { kind = "plane", size_m = [5.0], position_m = [0.0, 0.0, 2.5], texture = "noise:1" },
  { kind = "box", size_m = [0.2], position_m = [0.0, 0.0, 1.0], texture = "TEXTURES[0]" }]
"""


def test_a_scene_naming_an_unknown_texture_set_is_refused_at_load(tmp_path: Path,
                                                                  registry: Registry) -> None:
    message = error_of(tmp_path, registry, SCENE.replace("TEXTURES", "natural-holdou"))
    assert "scenario.toml" in message
    assert ("backend.params.scene.objects.1.texture: unknown texture set 'natural-holdou'; "
            "did you mean 'natural-holdout'? (available: folder, natural, natural-holdout")\
        in message
    scenario = load(tmp_path, registry, SCENE.replace("TEXTURES", "natural-holdout"))
    assert scenario.jobs()[0].backend.params.scene.objects[1].texture == "natural-holdout[0]"  # type: ignore[attr-defined]


def test_a_scene_is_checked_against_the_registry_the_scenario_is_loaded_with(
        tmp_path: Path, registry: Registry) -> None:
    """A texture set registered in-process counts for it (and not for the installed one)."""
    extra = load_registry([texture_set_plugin("test-stripes", "stripes")])
    text = SCENE.replace("TEXTURES", "stripes")
    assert load(tmp_path, extra, text).jobs()[0].backend.name == "mujoco"
    assert "objects.1.texture: unknown texture set 'stripes'" in error_of(tmp_path, registry,
                                                                         text)


def test_sweep_expands_a_grid_with_stable_ids(tmp_path: Path, registry: Registry) -> None:
    text = BASE + """
[[perturbations]]
name = "tilt"
params = { angle = 0 }

[sweep]
"perturbations.0.params.angle" = [2, 6, 16]
"protocol.train.ame_window" = [100, 200]
"""
    scenario = load(tmp_path, registry, text)
    ids = [c.id for c in scenario.conditions]
    assert ids == ["angle=2,ame_window=100", "angle=2,ame_window=200",
                   "angle=6,ame_window=100", "angle=6,ame_window=200",
                   "angle=16,ame_window=100", "angle=16,ame_window=200"]
    assert scenario.conditions[2].spec.perturbations[0].params.angle == 6.0  # type: ignore[attr-defined]
    assert len(scenario.jobs()) == 6 * 2


def test_sweep_with_nested_tables_and_by_name(tmp_path: Path, registry: Registry) -> None:
    text = BASE + """
[[perturbations]]
name = "blur"
params = { sigma = 1 }

[sweep.perturbations.blur.params]
sigma = [1, 4]
"""
    scenario = load(tmp_path, registry, text)
    assert [c.id for c in scenario.conditions] == ["sigma=1", "sigma=4"]


def test_sweep_over_whole_perturbation_lists(tmp_path: Path, registry: Registry) -> None:
    text = BASE + """
[sweep]
perturbations = [[], [{ name = "blur", params = { sigma = 4 } }],
                 [{ name = "roll", params = { angle = 5 } }]]
"""
    ids = [c.id for c in load(tmp_path, registry, text).conditions]
    assert ids == ["perturbations=none", "perturbations=blur4", "perturbations=roll5"]


def test_sweep_errors(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE + '\n[sweep]\n"scenario.seeds" = [1, 2]\n')
    assert "sweep.scenario.seeds: cannot sweep the scenario header" in message
    message = error_of(tmp_path, registry, BASE + '\n[sweep]\n"protocol.train.iterations" = 5\n')
    assert "expected a non-empty list" in message
    text = BASE + """
[[perturbations]]
name = "tilt"
params = { angle = 2 }

[sweep]
"perturbations.0.params.angle" = [2, 99]
"""
    message = error_of(tmp_path, registry, text)
    assert "[condition angle=99]: perturbations.0.params.angle: Input should be less than" \
        in message


def test_named_conditions(tmp_path: Path, registry: Registry) -> None:
    text = BASE + """
[[conditions]]
id = "control"

[[conditions]]
id = "tilt"
perturbations = [{ name = "tilt", params = { angle = 2 } }]

[sweep]
"protocol.train.ame_window" = [100, 200]
"""
    scenario = load(tmp_path, registry, text)
    assert [c.id for c in scenario.conditions] == [
        "control,ame_window=100", "control,ame_window=200", "tilt,ame_window=100",
        "tilt,ame_window=200"]
    assert scenario.conditions[0].spec.perturbations == ()
    assert scenario.conditions[3].spec.perturbations[0].name == "tilt"


def test_condition_errors(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE + '\n[[conditions]]\nprotocl = {}\nid = "a"\n')
    assert "conditions.0.protocl: a condition may override only" in message
    assert "did you mean 'protocol'?" in message
    message = error_of(tmp_path, registry, BASE + "\n[[conditions]]\nbackend = {}\n")
    assert "conditions.0.id: every condition needs an id" in message
    text = BASE + '\n[[conditions]]\nid = "a"\n\n[[conditions]]\nid = "a"\n'
    assert "two conditions share the id 'a'" in error_of(tmp_path, registry, text)


def test_set_overrides(tmp_path: Path, registry: Registry) -> None:
    scenario = load(tmp_path, registry, BASE, "protocol.train.iterations=400",
                    "scenario.seeds=3", "controllers.random.label=rnd",
                    "protocol.test.enabled=false", "textures.train=natural-holdout")
    job = scenario.jobs()[0]
    assert job.protocol.train.iterations == 400
    assert job.protocol.test.enabled is False
    assert job.label == "rnd" and scenario.seeds == 3
    assert job.textures.train.canonical() == "natural-holdout"
    assert scenario.overrides[0] == "protocol.train.iterations=400"


def test_set_override_errors(tmp_path: Path, registry: Registry) -> None:
    message = error_of(tmp_path, registry, BASE, "protocol.train.iterations")
    assert "expected KEY=VALUE" in message
    message = error_of(tmp_path, registry, BASE, "controllers.3.params.x=1")
    assert "index 3 is out of range (the list has 1 item(s))" in message
    message = error_of(tmp_path, registry, BASE, "controllers.aec.params.x=1")
    assert "no list item labelled or named 'aec' (items: random)" in message
    message = error_of(tmp_path, registry, BASE, "perturbations.0.params.angle=1")
    assert "there is no list 'perturbations' to index" in message
    message = error_of(tmp_path, registry, BASE, "protocol.trian.iterations=1")
    assert "protocol.trian: unknown key; did you mean 'train'?" in message


CONTROL_STATES = "results/artifacts/control/default/aec/seed{seed}/controller_state"
#: The states the shipped scenarios start from: the control's (the adaptation scenarios)
#: and the sensitivity study's random walks under tilt 2 and clean
#: (aec_sensitivity_walk_first).
START_STATES = (CONTROL_STATES, *(f"results/artifacts/aec_sensitivity_random_walk/{walk}/"
                                  "aec-random-walk/seed{seed}/controller_state"
                                  for walk in ("tilt2", "clean")))


@pytest.fixture
def start_states(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A working folder where every state a shipped scenario starts from is."""
    for states in START_STATES:
        for seed in range(5):
            state = tmp_path / states.format(seed=seed)
            state.parent.mkdir(parents=True)
            state.write_bytes(b"")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_the_shipped_scenarios_validate(registry: Registry, start_states: Path) -> None:
    from support import SCENARIOS

    from vbench._engine.suite import scenario_files

    files = scenario_files(sorted(SCENARIOS.glob("*.toml")))  # suites expanded
    assert len(files) >= 17
    for path in files:
        assert load_scenario(path, registry).jobs()


#: A hash of every job key of each shipped scenario as the leaderboard's runs were first
#: stored (computed at df0b2a1, before the typed contract, when the test drew its textures
#: with replacement): a database of that time still resumes under the old test draw.
PUBLISHED_KEYS = {
    "adaptation.toml": "df7c684154e89249",
    "aec_rates.toml": "ba2fb9934e47af6b",
    "blur_sweep.toml": "c5461daf767ab466",
    "classic_blur.toml": "fdbed69a3365aea4",
    "classic_pan.toml": "132c600d5cedfe46",
    "classic_roll.toml": "e87b6cdd5a46d9d4",
    "classic_tilt.toml": "586680f7878c5a60",
    "control.toml": "9fef31952904c562",
    "control_starts_0_10.toml": "aef7611bc636b999",
    "control_under_insults.toml": "33229efbddcf1437",
    "pan_sweep.toml": "78d440e5862435c4",
    "random_baseline.toml": "c68424db890eae35",
    "roll_sweep.toml": "447b017a34c0d89e",
    "smoke.toml": "9451f8f3f9e3c0df",
    "textured_pan_sweep.toml": "f5e5735c959d08cb",
    "tilt_sweep.toml": "8b1c7859fd834ed2",
}


def test_every_shipped_scenario_keeps_its_published_job_keys(registry: Registry,
                                                             start_states: Path) -> None:
    from support import SCENARIOS

    old_draw = ['protocol.test.texture_draw="replacement"']
    for name, pinned in PUBLISHED_KEYS.items():
        keys = [job.key for job in load_scenario(SCENARIOS / name, registry, old_draw).jobs(1)]
        assert hashlib.sha256(",".join(keys).encode()).hexdigest()[:16] == pinned, name
    for name, pinned in CYCLING_TEST_KEYS.items():
        keys = [job.key for job in load_scenario(SCENARIOS / name, registry).jobs(1)]
        assert hashlib.sha256(",".join(keys).encode()).hexdigest()[:16] == pinned, name


#: The same since the test cycles through its textures (``protocol.test.texture_draw``,
#: now "cycle" by default, is part of every tested job's key): the keys the republished
#: leaderboard's runs are stored under.
CYCLING_TEST_KEYS = {
    "adaptation.toml": "0cb830ddcf9706e0",
    "aec_rates.toml": "a9649d84a8515318",
    "backends.toml": "806f67ea5164ff37",
    "backends_trained.toml": "ecd55fbf0cead211",
    "blur_sweep.toml": "b9d40c3f92277a68",
    "classic_blur.toml": "d17152750b92ea1f",
    "classic_pan.toml": "e79430ce30c071bd",
    "classic_roll.toml": "bde961d36395596b",
    "classic_tilt.toml": "f63060b64fff659a",
    "control.toml": "7f4c46c6f2452def",
    "control_starts_0_10.toml": "d302d1e59e9e4486",
    "control_under_insults.toml": "9066058d3df73d5f",
    "pan_sweep.toml": "ab75a3430e47b3b7",
    "ppo.toml": "7d89787fb5d9db35",
    "random_baseline.toml": "889401cfa81a11e5",
    "roll_sweep.toml": "98546579b2434ec3",
    "smoke.toml": "30de5702e21a1cb1",
    "textured_pan_sweep.toml": "04646456aa546b0e",
    "tilt_sweep.toml": "846cbe234ee3517a",
}


def test_a_missing_start_file_is_named_once_per_key(registry: Registry, tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    from support import SCENARIOS

    (tmp_path / CONTROL_STATES.format(seed=2)).parent.mkdir(parents=True)
    (tmp_path / CONTROL_STATES.format(seed=2)).write_bytes(b"")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ScenarioError) as info:
        load_scenario(SCENARIOS / "control_under_insults.toml", registry)
    lines = str(info.value).splitlines()
    assert lines[0].endswith("[condition none]: controllers.0.params.init_state: no such file: "
                             "results/artifacts/control/default/aec/seed0/controller_state "
                             "(and 3 more of the 5 seeds)")
    assert all("seed2" not in line for line in lines)


def test_job_keys_stay_what_stored_runs_were_keyed_by(registry: Registry,
                                                       start_states: Path) -> None:
    """A job's key is its identity in a results database: if it changes, a rerun trains
    every stored job again instead of resuming. This is the key control.toml's first job
    has been stored under (a database written before ``protocol.train.enabled`` existed
    holds it); a new config key with a default must leave it alone."""
    from support import SCENARIOS

    first = load_scenario(SCENARIOS / "control.toml", registry).jobs(1)[0]
    assert first.canonical()["protocol"]["test"]["texture_draw"] == "cycle"
    (old,) = [job for job in load_scenario(SCENARIOS / "control.toml", registry,
                                           ['protocol.test.texture_draw="replacement"']
                                           ).jobs(1) if job.seed.index == 0]
    assert old.key == "1856586d889b4455a8aa"
    assert "enabled" not in old.canonical()["protocol"]["train"]
    assert "texture_draw" not in old.canonical()["protocol"]["test"]
    retest = load_scenario(SCENARIOS / "control_under_insults.toml", registry).jobs(1)[0]
    assert retest.canonical()["protocol"]["train"]["enabled"] is False


def test_a_test_only_scenario_ignores_the_onsets(tmp_path: Path, registry: Registry) -> None:
    text = """
        [protocol.train]
        enabled = {enabled}
        iterations = 1000
        [[controllers]]
        name = "random"
        [[perturbations]]
        name = "tilt"
        params = {{ angle = 2.0 }}
        onset = 5000
        """
    path = tmp_path / "s.toml"
    path.write_text(textwrap.dedent(text.format(enabled="false")))
    (job,) = load_scenario(path, registry).jobs()  # in the test every insult is on
    assert job.perturbations[0].schedule.onset == 5000
    path.write_text(textwrap.dedent(text.format(enabled="true")))
    with pytest.raises(ScenarioError, match=r"perturbations\.0\.onset: 5000 is not before"):
        load_scenario(path, registry)


def test_a_sweep_set_from_the_command_line_with_a_quoted_key(tmp_path: Path,
                                                             registry: Registry) -> None:
    text = BASE + '\n[[perturbations]]\nname = "tilt"\nparams = { angle = 1.0 }\n'
    scenario = load(tmp_path, registry, text, 'sweep."perturbations.0.params.angle"=[2, 6]')
    assert [c.id for c in scenario.conditions] == ["angle=2", "angle=6"]


def test_swept_strings_get_readable_ids_and_hashes_only_when_they_must(
        tmp_path: Path, registry: Registry, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    folders = []
    for name in ("x", "y"):
        folder = tmp_path / "images" / name
        folder.mkdir(parents=True)
        Image.fromarray((np.random.default_rng(0).random((200, 200)) * 255).astype(
            np.uint8)).save(folder / "a.png")
        folders.append(f"folder:images/{name}")
    text = BASE + f"\n[sweep]\n\"textures.test\" = {json.dumps(folders)}\n"
    ids = [c.id for c in load(tmp_path, registry, text).conditions]
    assert ids == ["test=folder-images-x", "test=folder-images-y"]
    assert ids == [c.id for c in load(tmp_path, registry, text).conditions]  # stable
    # two values that read alike, and one too long to read: hashes, still stable
    from vbench._engine.scenario import _format_value, _sweep_grid

    (axis,) = zip(*_sweep_grid({"a": ["p/q", "p:q", "z/" * 30]}, "s"), strict=True)
    for version in (1, 2):  # version 1: SHA-1, as stored; version 2: SHA-256
        labels = [label[version] for _, _, label in axis]
        assert len(set(labels)) == 3 and all(re.fullmatch(r"[0-9a-f]{8}", x)
                                             for x in labels[:2])
        assert _format_value("z/" * 30, version) == labels[2]
        assert re.fullmatch(r"[0-9a-f]{8}", labels[2])
    assert [label[1] for _, _, label in axis] != [label[2] for _, _, label in axis]


def test_a_test_too_short_for_its_set_is_warned_about(tmp_path: Path,
                                                      registry: Registry) -> None:
    path = tmp_path / "s.toml"
    body = '[textures]\ntest = "natural"\n[[controllers]]\nname = "random"\n'
    path.write_text(body)
    assert load_scenario(path, registry).warnings == (
        f"{path}: protocol.test: 1000 iterations with a new texture every 200 show 5 of "
        f"the 24 textures of 'natural' (make protocol.test.iterations at least 4800 to "
        f"show them all)",)
    path.write_text(body + "[protocol.test]\niterations = 4800\n")
    assert load_scenario(path, registry).warnings == ()
    path.write_text(body + "[protocol.test]\nenabled = false\n")
    assert load_scenario(path, registry).warnings == ()


def test_no_shipped_scenario_tests_on_part_of_its_set(registry: Registry,
                                                      start_states: Path) -> None:
    from support import SCENARIOS

    from vbench._engine.suite import scenario_files

    for path in scenario_files(sorted(SCENARIOS.glob("*.toml"))):
        assert load_scenario(path, registry).warnings == (), path


def test_a_controller_may_run_fewer_seeds_under_the_same_keys(tmp_path: Path,
                                                              registry: Registry) -> None:
    both = BASE.replace("seeds = 2", "seeds = 3") + '\n[[controllers]]\nname = "zdf"\n'
    fewer = both + "seeds = 1\n"
    all_jobs = load(tmp_path, registry, both).jobs()
    some = load(tmp_path, registry, fewer).jobs()
    assert [(j.label, j.seed_index) for j in some] == [
        ("random", 0), ("random", 1), ("random", 2), ("zdf", 0)]
    assert {j.key for j in some} < {j.key for j in all_jobs}
    assert "controllers.1.seeds" in error_of(tmp_path, registry, both + "seeds = 0\n")
