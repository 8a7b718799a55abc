"""Studies: a TOML design of cells run as sweeps, censused, with each hypothesis' verdict."""
