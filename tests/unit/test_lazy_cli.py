"""``vbench --help`` imports no command module, no numba and no matplotlib."""

from __future__ import annotations

import subprocess
import sys

import click

from vbench._cli.cli import COMMANDS, build_cli

HELP_IMPORTS = """
import sys
from vbench._cli.cli import main
assert main(["--help"]) == 0
heavy = sorted(name for name in sys.modules if name.split(".")[0] in
               {"numba", "matplotlib", "scipy", "mujoco", "pybullet", "ray", "torch"}
               or name.startswith("vbench._cli.commands.") and name != "vbench._cli.commands.lazy")
print("HEAVY", heavy)
"""


def test_help_imports_neither_commands_nor_kernels() -> None:
    done = subprocess.run([sys.executable, "-c", HELP_IMPORTS], capture_output=True,
                          text=True, check=True, timeout=120)
    assert "HEAVY []" in done.stdout, done.stdout[-2000:]
    for name in COMMANDS:
        assert name in done.stdout


def test_each_lazy_command_loads_and_shows_the_listed_help() -> None:
    cli = build_cli()
    context = click.Context(cli)
    for name, lazy in COMMANDS.items():
        command = cli.get_command(context, name)
        assert isinstance(command, click.Command), name
        assert command.get_short_help_str(200) == lazy.short_help
