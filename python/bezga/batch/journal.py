"""What makes a batch resumable: an append-only journal of finished queries, and the results table.

``DIR/journal.jsonl`` gets one JSON line per finished query (its key and its row) the moment it
arrives, flushed at once, so that Ctrl-C, a kill or a crash of the process loses nothing already
finished (the file is also fsynced every second against a crash of the machine). JSON keeps floats
bit for bit (shortest repr round trip). A rerun reads the journal and skips every query whose key
(id, cells, settings) is in it; a changed query has a new key and runs again.

``DIR/results.parquet`` is assembled from the journal, rows in the table's order, at the end of a
run and when it is interrupted; it is written under a temporary name and renamed into place.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from .._files import write_atomic
from .plan import LOG_BYTES, RESULT_FIELDS
from .queries import Query

__all__ = ["JOURNAL", "Journal", "RESULTS", "result_schema", "write_results"]

JOURNAL = "journal.jsonl"
RESULTS = "results.parquet"
_FSYNC_EVERY_S = 1.0


class Journal:
    """The journal of one output folder; ``done`` maps each key already in it to its row."""

    def __init__(self, out: Path):
        self.path = Path(out) / JOURNAL
        self.done: dict[str, dict] = _read(self.path)
        self._file = None
        self._synced = time.monotonic()

    def __enter__(self) -> Journal:
        self._file = open(self.path, "ab")
        if self._file.tell() and not _ends_with_newline(self.path):  # a line torn by a crash: close it off
            self._file.write(b"\n")
        return self

    def __exit__(self, *exc) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self._file = None

    def record(self, key: str, row: dict) -> None:
        """Append one finished query (its MCAP log, if any, is written first, atomically)."""
        log = row.pop(LOG_BYTES, None)
        if log is not None:
            target = self.path.parent / row["log"]
            target.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(target, lambda stream: stream.write(log))
        line = json.dumps({"key": key, "row": row}, separators=(",", ":")) + "\n"
        self.done[key] = row
        self._file.write(line.encode())
        self._file.flush()  # in the OS now: the process may die, the line stays
        if time.monotonic() - self._synced > _FSYNC_EVERY_S:
            os.fsync(self._file.fileno())
            self._synced = time.monotonic()


def result_schema(id_type: str):
    import pyarrow as pa

    types = {"id": pa.int64() if id_type == "int64" else pa.string(), "status": pa.string(), "success": pa.bool_(),
             "fitness": pa.float64(), "switches": pa.int64(), "total_available": pa.int64(),
             "min_clearance": pa.float64(), "coverage": pa.float64(), "executable": pa.bool_(),
             "arm_clearance": pa.float64(), "order": pa.int64(), "seed": pa.uint64(), "objective": pa.string(),
             "time_s": pa.float64(), "control_points": pa.list_(pa.list_(pa.float64())), "log": pa.string(),
             "error": pa.string()}
    return pa.schema([(name, types[name]) for name in RESULT_FIELDS])


def write_results(out: Path, queries: list[Query], keys: list[str], done: dict[str, dict],
                  id_type: str) -> tuple[Path, int]:
    """Write DIR/results.parquet: the finished queries, in the table's order. Returns (path, rows)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = [{name: done[key].get(name) for name in RESULT_FIELDS} for key in keys if key in done]
    table = pa.Table.from_pylist(rows, schema=result_schema(id_type))
    path = write_atomic(Path(out) / RESULTS, lambda stream: pq.write_table(table, stream))
    return path, len(rows)


def _read(path: Path) -> dict[str, dict]:
    done: dict[str, dict] = {}
    if not path.exists():
        return done
    with open(path, "rb") as f:
        for line in f:
            try:
                entry = json.loads(line)
                done[entry["key"]] = entry["row"]
            except (ValueError, KeyError, TypeError):  # a line torn by a crash: that query runs again
                continue
    return done


def _ends_with_newline(path: Path) -> bool:
    with open(path, "rb") as f:
        f.seek(-1, os.SEEK_END)
        return f.read(1) == b"\n"
