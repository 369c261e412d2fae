"""The numeric kernels pinned, so that a seed gives the same numbers on any x86-64 CPU.

OpenBLAS, NumPy and Numba pick their kernels by the CPU they run on (AVX-512 on one machine,
AVX2 on another), and a learning controller turns a last-bit difference into a different run.
Every x86-64 CPU with AVX2 and FMA runs the Haswell kernels, so vbench pins them there:
OpenBLAS's Haswell kernels, Numba compiling for Haswell's instruction set and nothing more,
NumPy without its AVX-512 loops (docs/reproduction.md, "Machines and reruns", tells how
this was found and what the labels ``pinned: haswell`` and ``pinned: haswell v2`` mean).

Numba needs two variables: with ``NUMBA_CPU_NAME`` alone it still adds every feature of the
host to the Haswell model, and its ``fastmath`` loops then vectorise differently per host. An
empty ``NUMBA_CPU_FEATURES`` leaves the model's own features.

NumPy names its AVX-512 targets by version: from 2.4 they are the groups ``X86_V4``,
``AVX512_ICL`` and ``AVX512_SPR`` (it ignores, with a warning, a name it does not dispatch
on, so 2.4 kept its AVX-512 loops under the older names ``AVX512F``, ``AVX512_SKX``...).
The version is read from the installed metadata, without importing NumPy.

PyTorch (the ``rl`` extra's policies) dispatches the same way, in three libraries: ATen's
own kernels, oneDNN and MKL; each is held to AVX2 (MKL by its conditional numerical
reproducibility). Unpinned, PPO's 300,000 steps from seed 0 scored 13.9 deg on an AVX-512
EPYC, and 1.99 pinned (examples/ppo_vergence.py).

The variables must be set before NumPy, OpenBLAS, Numba or PyTorch load: ``import vbench`` sets
them (a value the user set wins), the local pool's workers inherit them, and the Ray
executor passes them to its tasks. A process that loaded NumPy before vbench keeps the
kernels it chose; its runs in that process may then differ on another kind of CPU.
"""

from __future__ import annotations

import os
import platform
from importlib import metadata
from pathlib import Path

#: The pinned kernels of an x86-64 CPU with AVX2 and FMA (NumPy's: see numpy_avx512_targets).
HASWELL = {
    "OPENBLAS_CORETYPE": "Haswell",
    "NUMBA_CPU_NAME": "haswell",
    "NUMBA_CPU_FEATURES": "",  # the model's features only, not the host's (AVX-512)
}

#: PyTorch's kernels held to AVX2: ATen's dispatch, oneDNN's instruction set, MKL's code path.
TORCH_AVX2 = {
    "ATEN_CPU_CAPABILITY": "avx2",
    "ONEDNN_MAX_CPU_ISA": "AVX2",
    "MKL_CBWR": "AVX2",
}

#: NumPy's AVX-512 dispatch targets, from 2.4 on and before it.
NUMPY_AVX512_TARGETS = "X86_V4 AVX512_ICL AVX512_SPR"
NUMPY_AVX512_TARGETS_BEFORE_2_4 = ("AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX "
                                   "AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR")


def numpy_avx512_targets() -> str:
    """The AVX-512 targets of the installed NumPy, to disable (its metadata, not an import)."""
    try:
        major, minor = (int(part) for part in metadata.version("numpy").split(".")[:2])
    except (metadata.PackageNotFoundError, ValueError):
        return NUMPY_AVX512_TARGETS
    return NUMPY_AVX512_TARGETS if (major, minor) >= (2, 4) else NUMPY_AVX512_TARGETS_BEFORE_2_4


#: The label of runs made under the pins above.
PINNED_LABEL = "pinned: haswell v2"

CPUINFO = Path("/proc/cpuinfo")


def _first_cpu(cpuinfo: Path) -> dict[str, str]:
    """The fields of the first processor in /proc/cpuinfo (none when unreadable)."""
    try:
        text = cpuinfo.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return {}
    fields: dict[str, str] = {}
    for line in text.splitlines():
        name, colon, value = line.partition(":")
        if colon:
            fields.setdefault(name.strip(), value.strip())
    return fields


def _has_haswell_level(cpuinfo: Path = CPUINFO) -> bool:
    """Whether this CPU has AVX2 and FMA (read without loading NumPy)."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return False
    flags = _first_cpu(cpuinfo).get("flags", "").split()
    return "avx2" in flags and "fma" in flags


def cpu_label(cpuinfo: Path = CPUINFO) -> str:
    """The CPU a run ran on, for its provenance: model name, and whether it has AVX-512."""
    fields = _first_cpu(cpuinfo)
    model = fields.get("model name") or platform.processor() or platform.machine()
    return f"{model} (AVX-512)" if "avx512f" in fields.get("flags", "").split() else model


def pinned_variables() -> dict[str, str]:
    """The environment that pins this machine's kernels (none where it cannot)."""
    if not _has_haswell_level():
        return {}
    return {**HASWELL, **TORCH_AVX2, "NPY_DISABLE_CPU_FEATURES": numpy_avx512_targets()}


def pin_numerics() -> None:
    """Set the pinning variables in this process's environment, unless already set."""
    for name, value in pinned_variables().items():
        os.environ.setdefault(name, value)


def numerics_label() -> str:
    """What a run's kernels were pinned to, for its provenance."""
    pinned = pinned_variables()
    if pinned and all(os.environ.get(name) == value for name, value in pinned.items()):
        return PINNED_LABEL
    return "native"
