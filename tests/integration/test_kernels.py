"""The pinned kernels compute the same bits on any x86-64 CPU with AVX2 and FMA: every
Numba kernel of the shipped plugins, compiled by a real run, uses no AVX-512 register (zmm,
xmm/ymm 16-31, mask k0-k7) and no approximate instruction (rcp/rsqrt estimates differ
between Intel and AMD). With the host's features added to Numba's model, as before
December 19, every kernel of the AEC, planar and the baselines used zmm registers."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from support import SCENARIOS

from vbench import numerics

#: Runs the AEC's control and the classical baselines briefly (so each kernel compiles for
#: the types it really meets), then reports every compiled signature's instructions.
REPORT = """
import json, re, sys
import vbench
import numba
from vbench._cli.cli import main
folder, scenarios = sys.argv[1], sys.argv[2:]
for index, scenario in enumerate(scenarios):
    assert main(["run", scenario, "--db", f"{folder}/k{index}.db", "--no-progress",
                 "--set", "protocol.train.iterations=300",
                 "--set", "protocol.test.iterations=200", "--set", "scenario.seeds=1"]) == 0
found = {}
for name, module in sorted(sys.modules.items()):
    if not name.startswith("vbench"):
        continue
    for attribute, value in sorted(vars(module).items()):
        if isinstance(value, numba.core.registry.CPUDispatcher):
            for signature, assembly in value.inspect_asm().items():
                found[f"{name}.{attribute}{signature}"] = sorted(set(re.findall(
                    r"%zmm\\d+|%[xy]mm(?:1[6-9]|2\\d|3[01])\\b|%k[0-7]\\b"
                    r"|\\bv?rcp\\w*|\\bv?rsqrt\\w*", assembly)))
print(json.dumps(found))
"""


@pytest.mark.slow
@pytest.mark.skipif(not numerics.pinned_variables(),
                    reason="the pinned kernels are those of an x86-64 CPU with AVX2 and FMA")
def test_every_numba_kernel_avoids_avx512_and_estimates(tmp_path: Path) -> None:
    report = subprocess.run(
        [sys.executable, "-c", REPORT, str(tmp_path), str(SCENARIOS / "control.toml"),
         str(SCENARIOS / "classic_tilt.toml")],
        capture_output=True, text=True, check=False, timeout=900,
        env={"PATH": "/usr/bin:/bin", "NUMBA_CACHE_DIR": str(tmp_path / "numba")})
    assert report.returncode == 0, report.stderr[-3000:]
    kernels = json.loads(report.stdout.strip().splitlines()[-1])
    families = {name.rsplit(".", 1)[0] for name in kernels}
    assert {"vbench_aec.pursuit", "vbench_aec.patches", "vbench_planar.sampler",
            "vbench_classic.kernels"} <= families, sorted(kernels)
    offending = {name: hits for name, hits in kernels.items() if hits}
    assert not offending, offending
