"""``vbench plugins``: what is installed, what each plugin registers, and what failed."""

from __future__ import annotations

import json
from typing import Any

import click
from rich.console import Console
from rich.table import Table

from vbench._host.plugins import KINDS, Registry, default_registry


def describe(registry: Registry) -> dict[str, Any]:
    """A JSON-able description of the plugins, their components and failures."""
    plugins = []
    for name, info in sorted(registry.plugins.items()):
        components = []
        for kind, component in info.registered:
            spec = registry.components[kind][component]
            components.append({"kind": kind, "name": component, "description": spec.description,
                               "params": spec.params.model_json_schema()})
        plugins.append({"name": name, "module": info.module, "distribution": info.distribution,
                        "version": info.version, "components": components})
    failures = [{"plugin": f.plugin, "stage": f.stage, "error": f.error,
                 "traceback": f.traceback} for f in registry.failures]
    return {"plugins": plugins, "failures": failures,
            "components": {kind: registry.names(kind) for kind in KINDS}}


@click.command()
@click.option("--json", "as_json", is_flag=True, help="Print JSON (with parameter schemas).")
def plugins(as_json: bool) -> int:
    """List installed plugins, the components each registers, and plugins that failed."""
    registry = default_registry()
    if as_json:
        click.echo(json.dumps(describe(registry), indent=2))
        return 0
    console = Console()
    table = Table(title="vbench plugins")
    for column in ("plugin", "version", "registers"):
        table.add_column(column)
    for name, info in sorted(registry.plugins.items()):
        registers = "\n".join(f"{kind} {component}: "
                              f"{registry.components[kind][component].description}"
                              for kind, component in info.registered)
        table.add_row(name, f"{info.distribution} {info.version}".strip(), registers or "-")
    console.print(table)
    for failure in registry.failures:
        console.print(f"[red]failed[/] plugin {failure.plugin} ({failure.stage}): "
                      f"{failure.error}", markup=True, highlight=False)
    return 0
