"""The engine: scenario -> jobs -> protocol -> execution -> executors -> store.

Internal: not part of the plugin contract.
"""
