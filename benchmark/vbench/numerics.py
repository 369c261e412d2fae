"""The numeric kernels pinned, so that a seed gives the same numbers on any x86-64 CPU.

OpenBLAS, NumPy and Numba pick their kernels by the CPU they run on (AVX-512 here, AVX2
there), and a learning controller turns a last-bit difference into a different run: the
control published from one machine retrained to other numbers on an AMD EPYC, and forcing
OpenBLAS's Sandybridge kernels on that EPYC changed a 5,000-iteration run of the AEC.
Every x86-64 CPU with AVX2 and FMA runs the Haswell kernels, so vbench pins them there:
OpenBLAS's Haswell kernels, Numba compiling for Haswell, NumPy without its AVX-512 loops.

The variables must be set before NumPy, OpenBLAS or Numba load: ``import vbench`` sets
them (a value the user set wins), the local pool's workers inherit them, and the Ray
executor passes them to its tasks. A process that loaded NumPy before vbench keeps the
kernels it chose; its runs in that process may then differ on another kind of CPU.
"""

from __future__ import annotations

import os
import platform
from pathlib import Path

#: The pinned kernels of an x86-64 CPU with AVX2 and FMA.
HASWELL = {
    "OPENBLAS_CORETYPE": "Haswell",
    "NUMBA_CPU_NAME": "haswell",
    "NPY_DISABLE_CPU_FEATURES": "AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL "
                                "AVX512_ICL AVX512_SPR",
}


def _has_haswell_level(cpuinfo: Path = Path("/proc/cpuinfo")) -> bool:
    """Whether this CPU has AVX2 and FMA (read without loading NumPy)."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return False
    try:
        text = cpuinfo.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return False
    flags = next((line.split(":", 1)[1].split() for line in text.splitlines()
                  if line.startswith("flags")), [])
    return "avx2" in flags and "fma" in flags


def pinned_variables() -> dict[str, str]:
    """The environment that pins this machine's kernels (none where it cannot)."""
    return dict(HASWELL) if _has_haswell_level() else {}


def pin_numerics() -> None:
    """Set the pinning variables in this process's environment, unless already set."""
    for name, value in pinned_variables().items():
        os.environ.setdefault(name, value)


def numerics_label() -> str:
    """What a run's kernels were pinned to, for its provenance."""
    pinned = pinned_variables()
    if pinned and all(os.environ.get(name) == value for name, value in pinned.items()):
        return "pinned: haswell"
    return "native"
