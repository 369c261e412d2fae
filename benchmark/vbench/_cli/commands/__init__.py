"""One module per ``vbench`` subcommand."""
