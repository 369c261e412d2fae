"""What the robots' sim commands share on the command line."""

from __future__ import annotations

import json
from typing import Any

import click


def parse_param(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` as (key, value): VALUE as JSON, else the string itself."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise click.BadParameter(f"{text!r}: expected KEY=VALUE")
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value
