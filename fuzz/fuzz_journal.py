"""Coverage-guided fuzzing of the batch journal reader with atheris.

Each input is written as ``DIR/journal.jsonl`` and read by ``bezga.batch.journal.Journal``, as a
rerun of ``bezga batch`` does. The property: reading never raises, whatever the bytes (a torn,
corrupt, deeply nested or altered line is skipped and reported as "DIR/journal.jsonl:LINE: ...");
every row it keeps passes the results' column checks and goes into a results table; nothing hangs.

Seed corpus: fuzz/corpus-journal (real journals of a small batch, one with a failed row).
Short run (tests/python/test_fuzz_config.py, in CI):
    python fuzz/fuzz_journal.py NEW_DIR fuzz/corpus-journal -max_total_time=10 -seed=1 -timeout=10
Long run (docs/reliability.md):
    python fuzz/fuzz_journal.py NEW_DIR fuzz/corpus-journal -max_total_time=1200 -timeout=10 -artifact_prefix=findings/
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import atheris

with atheris.instrument_imports(include=["bezga.batch"]):
    from bezga.batch import journal as journal_module
    from bezga.batch.journal import JOURNAL, Journal, check_row

import pyarrow as pa

FOLDER = Path(tempfile.mkdtemp(prefix="bezga-fuzz-journal-"))
SCHEMAS = {kind: journal_module.result_schema(kind) for kind in ("int64", "string")}


def test_one_input(data: bytes) -> None:
    (FOLDER / JOURNAL).write_bytes(data)
    journal = Journal(FOLDER)  # the property: this never raises
    lines = data.count(b"\n") + (0 if data.endswith(b"\n") or not data else 1)
    assert len(journal.done) + len(journal.problems) <= lines, (len(journal.done), len(journal.problems), lines)
    for problem in journal.problems:
        assert problem.startswith(f"{FOLDER / JOURNAL}:"), problem
        assert all(c.isprintable() for c in problem), repr(problem)
    for row in journal.done.values():
        check_row(row)
        kind = "string" if isinstance(row["id"], str) else "int64"
        pa.Table.from_pylist([row], schema=SCHEMAS[kind])  # what write_results does with it


def main() -> None:
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
