"""One module per CLI command (see arap_gs.cli)."""
