"""OpenBLAS on one thread while the env computes, as in every vbench job.

The frames' pyramid reductions and the intrinsic reward's coder are OpenBLAS products,
whose bits change with its thread count, and OpenBLAS takes a thread per core unless
told. vbench runs each job on one BLAS thread; the env does the same for the time of a
``reset`` or ``step``, then puts back what the process had, so a seed gives the frames
of vbench's own job on any machine. (On these small products one thread is also about
twice as fast as two.)
"""

from __future__ import annotations

from types import TracebackType
from typing import Any

_libraries: list[Any] | None = None


def _blas_libraries() -> list[Any]:
    """The BLAS libraries loaded in this process, found once (a scan takes ~15 ms)."""
    global _libraries
    if _libraries is None:
        from threadpoolctl import ThreadpoolController

        _libraries = list(ThreadpoolController().select(user_api="blas").lib_controllers)
    return _libraries


class OneBlasThread:
    """A context (not to be nested): BLAS on one thread inside, the process's count after."""

    def __init__(self) -> None:
        self._saved: list[int] = []

    def __enter__(self) -> OneBlasThread:
        libraries = _blas_libraries()
        self._saved = [int(library.num_threads) for library in libraries]
        for library in libraries:
            library.set_num_threads(1)
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        for library, threads in zip(_blas_libraries(), self._saved, strict=True):
            library.set_num_threads(threads)
