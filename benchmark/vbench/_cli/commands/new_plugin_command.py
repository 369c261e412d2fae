"""``vbench new-plugin NAME --kind KIND``: write a plugin package skeleton."""

from __future__ import annotations

from pathlib import Path

import click

from vbench._cli.scaffold import KINDS
from vbench._cli.scaffold import new_plugin as write_plugin


@click.command("new-plugin")
@click.argument("name")
@click.option("--kind", required=True, type=click.Choice(list(KINDS)),
              help="What the plugin provides.")
@click.option("--dir", "directory", default=".", show_default=True,
              type=click.Path(file_okay=False), help="Where to create vbench-NAME/.")
def new_plugin(name: str, kind: str, directory: str) -> int:
    """Write vbench-NAME/: a pip-installable plugin with one KIND and a conformance test."""
    root = write_plugin(name, kind, Path(directory))
    click.echo(f"wrote {root}/ (a {kind}); next:\n"
               f"  pip install -e '{root}[test]'\n"
               f"  vbench plugins                 # lists '{name}'\n"
               f"  python -m pytest {root}/tests  # runs vbench's conformance kit on it")
    return 0
