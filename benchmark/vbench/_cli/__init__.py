"""The command line: ``vbench`` and its commands.

Internal: not part of the plugin contract.
"""
