"""The work behind ``bezga plan`` and ``bezga survey`` (the CLI parses, these run), and what every
run of the CLI shares with the seed paper's experiments: progress, logged runs, trajectories."""
