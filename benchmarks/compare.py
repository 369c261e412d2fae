"""Measure another revision against this working tree, side by side, in one run.

    python benchmarks/compare.py 8ade34d [--rounds 3] [--json out.json]

The other revision is checked out into a temporary git worktree and run from there (its
``benchmark/`` and ``plugins/`` first on ``PYTHONPATH``, with this environment's
packages). Both versions are measured in turns (old, new, old, new, ...), each measure
keeps its best of ``--rounds``, and the table gives both and their ratio. Every figure is
CPU time (the process's user + system seconds), not wall time: on a shared machine a
process waiting for a core loses wall time but no CPU time, so the figures hold under
load far better than wall clocks do (what load still costs, in caches, both versions
pay alike, turn by turn).

Measured, each in a fresh process:

- per training iteration of each controller on planar (clean, and the AEC under tilt
  and blur): the loop the protocol runs, after a warm-up, best of 3 chunks;
- per training iteration as a job pays it (the issue's measure): the CPU time between a
  500- and a 4,500-iteration ``vbench run`` of each controller, over the 4,000 between;
- a job's fixed cost: ``vbench run`` of a 200-iteration AEC job (its 1,000-iteration test
  included);
- ``vbench --help``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCENARIO = """
[scenario]
name = "speed"
seeds = 1
seed = 2013
[textures]
train = "natural"
test = "natural-holdout"
[[controllers]]
name = "{controller}"
"""
#: The training lengths of the marginal measure: (long - short) iterations apart.
MARGINAL_ITERATIONS = (500, 4500)
#: One controller's training loop on planar, as the protocol steps it (render the window
#: in both eyes, the right one through the insult; act and learn; move the eyes; a new
#: stimulus every 10 steps), through the registry: the same code runs on both versions
#: (it imports the host's modules from either layout).
ITERATION = """
import itertools, sys, time
import vbench
import numpy as np
from threadpoolctl import threadpool_limits
from vbench.api import ControllerContext, PerturbationContext
from vbench.testing import Viewer
try:  # the layout since the shape redesign
    from vbench._host.plugins import default_registry
    from vbench._host.textures import load_texture_set
except ImportError:  # before it (8ade34d)
    from vbench.plugins import default_registry
    from vbench.textures import load_texture_set
from vbench_planar import PlanarBackend

name, insult, warmup, steps = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
registry = default_registry()
natural = load_texture_set(registry, "natural")
spec = registry.get("controller", name)
seed = np.random.SeedSequence(0)
controller = spec.build(spec.validate({}), ControllerContext(np.random.default_rng(seed), seed))
backend = PlanarBackend()
insults = []
if insult:
    kind, value = insult.split("=")
    perturbation = registry.get("perturbation", kind)
    parameter = "sigma" if kind == "blur" else "angle"
    insults.append(perturbation.build(perturbation.validate({parameter: float(value)}),
                                      PerturbationContext(backend.camera,
                                                          np.random.default_rng(seed), seed)))
eyes = Viewer(backend, controller.observation_size, insults)
rng = np.random.default_rng(1)
counter = itertools.count()

def step():
    i = next(counter)
    if i % 10 == 0:
        backend.set_stimulus(natural.textures[int(rng.integers(len(natural)))],
                             float(rng.uniform(0.5, 2.0)))
        backend.set_vergence(float(rng.integers(1, 17)))
    backend.set_vergence(backend.vergence_deg + controller.act(eyes.observe(), i % 10 == 0))

with threadpool_limits(limits=1):
    for _ in range(warmup):
        step()
    best = float("inf")
    for _ in range(3):
        started = time.process_time()
        for _ in range(steps):
            step()
        best = min(best, (time.process_time() - started) / steps)
print(best * 1e6)
"""
#: label -> (controller, insult, warm-up steps, timed steps per chunk)
ITERATION_CASES = {
    "aec": ("aec", "", 500, 1000),
    "aec, tilt 2": ("aec", "tilt=2", 500, 1000),
    "aec, blur 4": ("aec", "blur=4", 500, 1000),
    "correlation": ("correlation", "", 300, 2000),
    "phase": ("phase", "", 300, 1000),
    "zdf": ("zdf", "", 300, 1000),
}


@dataclass(frozen=True)
class Version:
    name: str
    root: Path

    def environment(self) -> dict[str, str]:
        env = dict(os.environ)
        paths = [str(self.root / "benchmark"), str(self.root / "plugins")]
        env["PYTHONPATH"] = os.pathsep.join([*paths, env.get("PYTHONPATH", "")]).rstrip(
            os.pathsep)
        return env

    def vbench(self, *args: str, cwd: Path) -> float:
        """CPU seconds (user + system) of ``vbench ARGS`` run from this version's code."""
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, "-m", "vbench", *args], cwd=cwd, check=True,
                       env=self.environment(), stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def per_iteration_us(version: Version, case: str, folder: Path) -> float:
    controller, insult, warmup, steps = ITERATION_CASES[case]
    done = subprocess.run([sys.executable, "-c", ITERATION, controller, insult, str(warmup),
                           str(steps)], cwd=folder, check=True, capture_output=True,
                          text=True, env=version.environment())
    return float(done.stdout.strip().splitlines()[-1])


def job_cpu_s(version: Version, folder: Path, controller: str = "aec",
              iterations: int = 200, *extra: str) -> float:
    """CPU seconds of ``vbench run`` of one job of ``controller`` (a fresh process)."""
    scenario = folder / "speed.toml"
    scenario.write_text(SCENARIO.format(controller=controller))
    db = folder / "job.db"
    db.unlink(missing_ok=True)
    return version.vbench("run", str(scenario), "--db", str(db), "--jobs", "1",
                          "--no-progress", "--set", f"protocol.train.iterations={iterations}",
                          *extra, cwd=folder)


def marginal_us(version: Version, folder: Path, controller: str) -> float:
    """A training iteration's cost as a whole job pays it, recording included: the CPU
    time between a short and a long ``vbench run`` over their difference in iterations."""
    short, long = MARGINAL_ITERATIONS
    test = ("--set", "protocol.test.iterations=100")
    times = [job_cpu_s(version, folder, controller, n, *test) for n in (short, long)]
    return (times[1] - times[0]) / (long - short) * 1e6


def measure(version: Version, folder: Path) -> dict[str, float]:
    out = {f"{case} (us/iteration)": per_iteration_us(version, case, folder)
           for case in ITERATION_CASES}
    for controller in ("aec", "correlation", "phase", "zdf"):
        out[f"{controller}, marginal in a job (us/iteration)"] = marginal_us(version, folder,
                                                                              controller)
    out["200-iteration AEC job (CPU s)"] = job_cpu_s(version, folder)
    out["vbench --help (CPU s)"] = version.vbench("--help", cwd=folder)
    return out


def worktree(revision: str, folder: Path) -> Path:
    path = folder / "old"
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", str(path),
                    revision], check=True, capture_output=True)
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the revision to compare with (e.g. 8ade34d)")
    parser.add_argument("--rounds", type=int, default=3, help="best of this many turns")
    parser.add_argument("--json", type=Path, default=None, help="also write the figures here")
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="vbench-compare-"))
    old_root = worktree(args.revision, folder)
    versions = [Version(args.revision, old_root), Version("this tree", REPO)]
    best: dict[str, dict[str, float]] = {v.name: {} for v in versions}
    try:
        for _ in range(args.rounds + 1):  # the first turn compiles each version's kernels
            for version in versions:
                work = folder / "work" / version.name.replace(" ", "_")
                work.mkdir(parents=True, exist_ok=True)
                for key, value in measure(version, work).items():
                    best[version.name][key] = min(value, best[version.name].get(key, value))
                print(f"turn done: {version.name}", file=sys.stderr, flush=True)
    finally:
        subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force",
                        str(old_root)], check=False, capture_output=True)
        shutil.rmtree(folder, ignore_errors=True)
    old, new = (best[v.name] for v in versions)
    print(f"| measure (best of {args.rounds}) | {args.revision} | this tree | ratio |")
    print("|---|---|---|---|")
    for key in old:
        print(f"| {key} | {old[key]:,.3g} | {new[key]:,.3g} | {old[key] / new[key]:.2f}x |")
    print(f"\nload average at the end: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    if args.json:
        args.json.write_text(json.dumps({"revision": args.revision, "old": old, "new": new},
                                        indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
