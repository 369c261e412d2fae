"""The numeric kernels are pinned where the CPU can run the pinned ones, and loaded so."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest
from support import require

from vbench import numerics

X86_64 = platform.machine().lower() in ("x86_64", "amd64")

#: Imports vbench first in a fresh interpreter, then reports the kernels each library chose.
KERNELS_REPORT = """
import json
import vbench
import numpy
import threadpoolctl
from numba.core.registry import cpu_target
from numpy._core._multiarray_umath import __cpu_features__
_, cpu, features = cpu_target.target_context.codegen().magic_tuple()
print(json.dumps({
    "numba": [cpu, features],
    "numpy_avx512": sorted(name for name in ("X86_V4", "AVX512_SKX", "AVX512_ICL",
                                              "AVX512_SPR") if __cpu_features__.get(name)),
    "openblas": [info.get("architecture") for info in threadpoolctl.threadpool_info()
                 if info["internal_api"] == "openblas"],
}))
"""


def _cpuinfo(tmp_path: Path, flags: str, model: str = "Some CPU") -> Path:
    path = tmp_path / "cpuinfo"
    path.write_text(f"processor\t: 0\nvendor_id\t: x\nmodel name\t: {model}\n"
                    f"flags\t\t: {flags}\n\nprocessor\t: 1\n")
    return path


@pytest.mark.skipif(not X86_64, reason="the pinned kernels are x86-64's")
def test_only_a_cpu_with_avx2_and_fma_is_pinned(tmp_path: Path) -> None:
    assert numerics._has_haswell_level(_cpuinfo(tmp_path, "fpu sse2 avx avx2 fma bmi2"))
    assert not numerics._has_haswell_level(_cpuinfo(tmp_path, "fpu sse2 avx"))
    assert not numerics._has_haswell_level(tmp_path / "missing")


def test_the_cpu_label_names_the_model_and_avx512(tmp_path: Path) -> None:
    assert numerics.cpu_label(_cpuinfo(tmp_path, "avx2 fma avx512f", "AMD EPYC")) == (
        "AMD EPYC (AVX-512)")
    assert numerics.cpu_label(_cpuinfo(tmp_path, "avx2 fma", "Intel Xeon")) == "Intel Xeon"


def test_importing_vbench_pinned_this_process() -> None:
    for name, value in numerics.pinned_variables().items():
        assert os.environ[name] == value
    expected = numerics.PINNED_LABEL if numerics.pinned_variables() else "native"
    assert numerics.numerics_label() == expected


@pytest.mark.skipif(not X86_64 or not numerics.pinned_variables(),
                    reason="the pinned kernels are those of an x86-64 CPU with AVX2 and FMA")
def test_the_libraries_load_the_pinned_kernels() -> None:
    """Not the variables but what they do: Numba compiles for Haswell's features alone (not
    the host's), NumPy dispatches no AVX-512 loop, OpenBLAS runs its Haswell kernels."""
    environment = {name: value for name, value in os.environ.items()
                   if name not in numerics.pinned_variables()}
    report = subprocess.run([sys.executable, "-c", KERNELS_REPORT], env=environment,
                            capture_output=True, text=True, check=True)
    kernels = json.loads(report.stdout)
    assert kernels["numba"] == ["haswell", ""]
    assert kernels["numpy_avx512"] == []
    assert kernels["openblas"] and set(kernels["openblas"]) == {"Haswell"}


#: Imports vbench first in a fresh interpreter, then reports ATen's dispatch level.
TORCH_REPORT = """
import vbench
import torch
print(torch.backends.cpu.get_cpu_capability())
"""


@pytest.mark.skipif(not X86_64 or not numerics.pinned_variables(),
                    reason="the pinned kernels are those of an x86-64 CPU with AVX2 and FMA")
def test_torch_loads_its_avx2_kernels() -> None:
    """PyTorch (the rl extra) dispatches AVX2, not AVX-512, after ``import vbench``."""
    require("torch", "rl")
    environment = {name: value for name, value in os.environ.items()
                   if name not in numerics.pinned_variables()}
    report = subprocess.run([sys.executable, "-c", TORCH_REPORT], env=environment,
                            capture_output=True, text=True, check=True)
    assert report.stdout.strip() == "AVX2"
