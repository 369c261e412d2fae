"""vbench: a plugin-based benchmark suite for active binocular vision."""

from vbench.hookspecs import hookimpl

__version__ = "0.1.0"
__all__ = ["__version__", "hookimpl"]
