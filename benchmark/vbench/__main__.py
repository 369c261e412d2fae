"""``python -m vbench``: the command line."""

from vbench.cli import entry

if __name__ == "__main__":
    entry()
