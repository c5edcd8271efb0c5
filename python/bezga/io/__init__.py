"""Reading and writing: run files (TOML), robot parameter files, guarded file access, result logs (MCAP)."""
