"""How every output words a result: numbers and vectors, the status and its reason, and the pieces of
the summary.md tables that ``bezga plan`` and ``bezga paper`` share."""
