"""OpenBLAS on one thread while the env computes, as in every vbench job.

The frames' pyramid reductions and the intrinsic reward's coder are OpenBLAS products,
whose bits change with its thread count, and OpenBLAS takes a thread per core unless
told. vbench runs each job on one BLAS thread; the env does the same for the time of a
``reset`` or ``step``, then puts back what the process had, so a seed gives the frames
of vbench's own job on any machine. (On these small products one thread is also about
twice as fast as two.)
"""

from __future__ import annotations

from contextlib import AbstractContextManager
from typing import Any

_blas: Any = None


def one_blas_thread() -> AbstractContextManager[Any]:
    """threadpoolctl's limiter to one BLAS thread, on the BLAS libraries loaded at the
    first call (found once: a scan takes ~15 ms, a step ~0.5 ms)."""
    global _blas
    if _blas is None:
        from threadpoolctl import ThreadpoolController

        _blas = ThreadpoolController().select(user_api="blas")
    limiter: AbstractContextManager[Any] = _blas.limit(limits=1)
    return limiter
