"""One module per ``evolve`` sub-command (argument parsing and output only)."""
