"""The plugin host: entry points, the registry and the texture sets it loads.

Internal: not part of the plugin contract.
"""
