"""The numeric kernels are pinned where the CPU can run the pinned ones."""

from __future__ import annotations

import os
import platform
from pathlib import Path

import pytest

from vbench import numerics


def _cpuinfo(tmp_path: Path, flags: str) -> Path:
    path = tmp_path / "cpuinfo"
    path.write_text(f"processor\t: 0\nvendor_id\t: x\nflags\t\t: {flags}\n\nprocessor\t: 1\n")
    return path


@pytest.mark.skipif(platform.machine().lower() not in ("x86_64", "amd64"),
                    reason="the pinned kernels are x86-64's")
def test_only_a_cpu_with_avx2_and_fma_is_pinned(tmp_path: Path) -> None:
    assert numerics._has_haswell_level(_cpuinfo(tmp_path, "fpu sse2 avx avx2 fma bmi2"))
    assert not numerics._has_haswell_level(_cpuinfo(tmp_path, "fpu sse2 avx"))
    assert not numerics._has_haswell_level(tmp_path / "missing")


def test_importing_vbench_pinned_this_process() -> None:
    for name, value in numerics.pinned_variables().items():
        assert os.environ[name] == value
    expected = "pinned: haswell" if numerics.pinned_variables() else "native"
    assert numerics.numerics_label() == expected
