"""vbench: a plugin-based benchmark suite for active binocular vision."""

from vbench.numerics import pin_numerics

pin_numerics()  # before anything loads NumPy, OpenBLAS or Numba (vbench.numerics says why)

from vbench.hookspecs import hookimpl  # noqa: E402

__version__ = "0.1.0"
__all__ = ["__version__", "hookimpl"]
