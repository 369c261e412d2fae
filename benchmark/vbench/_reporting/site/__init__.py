"""The leaderboard as a static site: records of the published scenarios -> HTML pages."""

from vbench._reporting.site.build import build_site

__all__ = ["build_site"]
