"""The seed paper's experiments: the runs behind `bezga paper`, their tables and summary."""
