"""The simulated-head backends' job keys stay what stored runs were keyed by.

The keys below were computed before planar, mujoco and pybullet shared their plumbing
(one base, ``PlanarParams`` derived from the shared head parameters): a job's key hashes
its backend's params dump, so a refactor of the params must leave it alone. They are
version-1 keys, as the stores of that time hold them.
"""

from __future__ import annotations

from pathlib import Path

from support import SCENARIOS, require, write_scenario

from vbench._engine.scenario import load_scenario
from vbench._host.plugins import Registry

require("mujoco", "mujoco")
require("pybullet", "pybullet")

SCENARIO = """
[scenario]
name = "keys"
seeds = 1

[protocol.train]
iterations = 200

[protocol.test]
iterations = 100

[[controllers]]
name = "random"

[[conditions]]
id = "planar"
backend = { name = "planar" }

[[conditions]]
id = "planar-tuned"

[conditions.backend]
name = "planar"
params = { sampling = "trilinear", width = 256, background = 0.25, vergence_max_deg = 15.0 }

[[conditions]]
id = "mujoco"
backend = { name = "mujoco" }

[[conditions]]
id = "pybullet"
backend = { name = "pybullet", params = { sampling = "full", focal_px = 300.0 } }
"""

#: condition -> the key of its first job, from the code before the shared base
KEYS = {"planar": "01fbbaf4569a548f450a", "planar-tuned": "fd490e2a8455ec87b200",
        "mujoco": "ccf7d0f3046267d945a8", "pybullet": "6370a4d7134571ed75b6"}
#: scenarios/scene3d.toml's first job (mujoco with a scene of two objects)
SCENE3D_KEY = "d6b847b44edfe97b4d8b"


def test_the_simulated_backends_keep_their_job_keys(tmp_path: Path, registry: Registry) -> None:
    jobs = load_scenario(write_scenario(tmp_path, SCENARIO), registry).jobs(1)
    assert {job.condition: job.key for job in jobs} == KEYS


def test_a_scene_keeps_its_job_key(registry: Registry) -> None:
    assert load_scenario(SCENARIOS / "scene3d.toml", registry).jobs(1)[0].key == SCENE3D_KEY
