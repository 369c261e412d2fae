"""Options shared by several commands."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import click

from vbench._shipping.catalog import locate

DEFAULT_DB = "results/vbench.db"

db_option = click.option(
    "--db", "db", default=DEFAULT_DB, show_default=True, type=click.Path(dir_okay=False),
    help="SQLite results database.")


def set_option(function: Callable[..., Any]) -> Callable[..., Any]:
    return click.option(
        "--set", "overrides", multiple=True, metavar="KEY=VALUE",
        help="Override a scenario key, e.g. --set protocol.train.iterations=2000 "
             "(repeatable; VALUE is TOML, else a string).")(function)


def announce_located(arguments: tuple[str, ...]) -> None:
    """Tell which file each scenario argument names where a shipped name is involved."""
    for argument in arguments:
        note = locate(argument).note
        if note:
            click.echo(note, err=True)
