"""Shipping: the scenario catalog and its cost model, result records, verify.

Internal: not part of the plugin contract.
"""
