"""Reporting: the leaderboard, its site, figures and the landscape probe.

Internal: not part of the plugin contract.
"""
