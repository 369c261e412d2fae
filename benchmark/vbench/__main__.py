"""``python -m vbench``: the command line."""

from vbench._cli.cli import entry

if __name__ == "__main__":
    entry()
