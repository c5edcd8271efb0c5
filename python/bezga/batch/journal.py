"""What makes a batch resumable: an append-only journal of finished queries, and the results table.

``DIR/journal.jsonl`` gets one JSON line per finished query (its key and its row) the moment it
arrives, flushed at once, so that Ctrl-C, a kill or a crash of the process loses nothing already
finished (the file is also fsynced every second against a crash of the machine). JSON keeps floats
bit for bit (shortest repr round trip). A rerun reads the journal and skips every query whose key
(id, cells, settings) is in it; a changed query has a new key and runs again.

``DIR/results.parquet`` is assembled from the journal, rows in the table's order, at the end of a
run and when it is interrupted; it is written under a temporary name and renamed into place.

Each line carries a checksum of its key and row, and each row is checked against the results'
column types when read: a corrupt, torn or altered line is skipped and reported (``problems``,
as "DIR/journal.jsonl:LINE: reason"), and its query simply runs again. A line never stops a rerun.

``lock_folder`` takes an exclusive ``flock`` on ``DIR/batch.lock`` for the whole run, so that two
batches on one folder never both plan every query; the second is told which process holds it.
"""

from __future__ import annotations

import hashlib
import json
import math
import numbers
import os
import stat
import sys
import time
from pathlib import Path
from typing import BinaryIO

from ..io.files import InputFileError, make_folder, open_append, open_input, printable, write_atomic
from .plan import LOG_BYTES, RESULT_FIELDS
from .queries import Query

__all__ = ["JOURNAL", "Journal", "LOCK", "RESULTS", "check_row", "lock_folder", "result_schema", "write_results"]

JOURNAL = "journal.jsonl"
RESULTS = "results.parquet"
LOCK = "batch.lock"
_FSYNC_EVERY_S = 1.0
_MAX_LINE = 1 << 20  # a row is a few kB; a longer line is damage, skipped without being parsed


class Journal:
    """The journal of one output folder; ``done`` maps each key already in it to its row (of the
    columns ``fields``: RESULT_FIELDS, or SEVEN_JOINT_RESULT_FIELDS for a seven-joint arm)."""

    def __init__(self, out: Path, fields: tuple[str, ...] = RESULT_FIELDS):
        self.path = Path(out) / JOURNAL
        self.problems: list[str] = []  # "DIR/journal.jsonl:LINE: reason", one per line skipped
        self.done: dict[str, dict] = _read(self.path, self.problems, fields)
        self._file: BinaryIO | None = None
        self._synced = time.monotonic()

    def __enter__(self) -> Journal:
        self._file = stream = open_append(self.path)  # never through a symlink planted in the folder
        if stream.tell() and not _ends_with_newline(self.path):  # a line torn by a crash: close it off
            stream.write(b"\n")
        return self

    def __exit__(self, *exc) -> None:
        stream = self._opened()
        stream.flush()
        os.fsync(stream.fileno())
        stream.close()
        self._file = None

    def _opened(self) -> BinaryIO:
        """The journal file, open between ``__enter__`` and ``__exit__``."""
        if self._file is None:
            raise RuntimeError(f"{self.path}: the journal is written to outside its with block")
        return self._file

    def record(self, key: str, row: dict) -> None:
        """Append one finished query (its MCAP log, if any, is written first, atomically)."""
        log = row.pop(LOG_BYTES, None)
        if log is not None:
            target = self.path.parent / row["log"]
            make_folder(target.parent)  # DIR/logs: refused if it is a link to somewhere else
            write_atomic(target, lambda stream: stream.write(log))
        line = json.dumps({"key": key, "row": row, "check": _check(key, row)}, separators=(",", ":")) + "\n"
        self.done[key] = row
        stream = self._opened()
        stream.write(line.encode())
        stream.flush()  # in the OS now: the process may die, the line stays
        if time.monotonic() - self._synced > _FSYNC_EVERY_S:
            os.fsync(stream.fileno())
            self._synced = time.monotonic()


def result_schema(id_type: str, fields: tuple[str, ...] = RESULT_FIELDS):
    import pyarrow as pa

    types = {
        "id": pa.int64() if id_type == "int64" else pa.string(),
        "status": pa.string(),
        "reason": pa.string(),
        "success": pa.bool_(),
        "fitness": pa.float64(),
        "switches": pa.int64(),
        "total_available": pa.int64(),
        "min_clearance": pa.float64(),
        "coverage": pa.float64(),
        "one_branch": pa.bool_(),
        "arm_clearance": pa.float64(),
        "redundancy_min": pa.float64(),
        "redundancy_max": pa.float64(),
        "largest_redundancy_step": pa.float64(),
        "joint_step_limit": pa.float64(),
        "order": pa.int64(),
        "seed": pa.uint64(),
        "objective": pa.string(),
        "time_s": pa.float64(),
        "control_points": pa.list_(pa.list_(pa.float64())),
        "log": pa.string(),
        "error": pa.string(),
    }
    return pa.schema([(name, types[name]) for name in fields])


def write_results(
    out: Path,
    queries: list[Query],
    keys: list[str],
    done: dict[str, dict],
    id_type: str,
    fields: tuple[str, ...] = RESULT_FIELDS,
) -> tuple[Path, int]:
    """Write DIR/results.parquet: the finished queries, in the table's order. Returns (path, rows)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = [{name: done[key].get(name) for name in fields} for key in keys if key in done]
    table = pa.Table.from_pylist(rows, schema=result_schema(id_type, fields))
    path = write_atomic(Path(out) / RESULTS, lambda stream: pq.write_table(table, stream))
    return path, len(rows)


def _check(key: str, row: dict) -> str:
    """A checksum of one journal entry: a value changed on disk (by hand, by damage) is noticed."""
    text = json.dumps({"key": key, "row": row}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _read(path: Path, problems: list[str], fields: tuple[str, ...]) -> dict[str, dict]:
    done: dict[str, dict] = {}
    try:
        f = open_input(path, what="journal")
    except FileNotFoundError:
        return done
    with f:
        number = 0
        while True:
            line = f.readline(_MAX_LINE + 1)
            if not line:
                break
            number += 1
            if len(line) > _MAX_LINE and not line.endswith(b"\n"):
                while line and not line.endswith(b"\n"):  # skip the rest of it, a block at a time
                    line = f.readline(_MAX_LINE)
                problems.append(f"{path}:{number}: a line longer than {_MAX_LINE:,} bytes")
                continue
            try:
                key, row = _entry(line, fields)
            except ValueError as exc:
                problems.append(f"{path}:{number}: {printable(exc)[:200]}")
                continue
            done[key] = row
    return done


def _entry(line: bytes, fields: tuple[str, ...]) -> tuple[str, dict]:
    """The key and row of one journal line; ValueError saying what is wrong with it."""
    if not line.endswith(b"\n"):
        raise ValueError("a line torn by an interrupted run (no newline)")
    if not line.strip():
        raise ValueError("an empty line")
    try:
        entry = json.loads(line)
    except RecursionError:
        raise ValueError("not JSON: nested too deeply") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"not JSON ({exc})") from None
    if not isinstance(entry, dict) or set(entry) != {"key", "row", "check"}:
        keys = sorted(entry) if isinstance(entry, dict) else type(entry).__name__
        raise ValueError(f"expected an object with key, row and check, got {keys}")
    key, row = entry["key"], entry["row"]
    if not (isinstance(key, str) and len(key) == 64 and all(c in "0123456789abcdef" for c in key)):
        raise ValueError("key: not a query key (64 hexadecimal digits)")
    check_row(row, fields)
    if entry["check"] != _check(key, row):
        raise ValueError("the checksum does not match: the line was changed or damaged")
    return key, row


_INT64 = (-(2**63), 2**63 - 1)
_KINDS = {
    "id": "id",
    "status": "status",
    "reason": "str",
    "success": "bool",
    "fitness": "float",
    "switches": "int",
    "total_available": "int",
    "min_clearance": "float",
    "coverage": "float",
    "one_branch": "bool",
    "arm_clearance": "float",
    "redundancy_min": "float",
    "redundancy_max": "float",
    "largest_redundancy_step": "float",
    "joint_step_limit": "float",
    "order": "int",
    "seed": "uint",
    "objective": "str",
    "time_s": "float",
    "control_points": "points",
    "log": "str",
    "error": "str",
}


def check_row(row, fields: tuple[str, ...] = RESULT_FIELDS) -> None:
    """ValueError naming the column unless ``row`` has exactly the results' columns ``fields``, each of
    its type (result_schema) or empty: what a journal line must hold to go into results.parquet."""
    if not isinstance(row, dict):
        raise ValueError(f"row: expected an object, got {type(row).__name__}")
    if set(row) != set(fields):
        missing, extra = set(fields) - set(row), set(row) - set(fields)
        raise ValueError(
            "row: "
            + "; ".join(
                filter(
                    None,
                    [
                        f"missing {', '.join(sorted(missing))}" if missing else "",
                        f"unknown {', '.join(sorted(map(str, extra)))[:100]}" if extra else "",
                    ],
                )
            )
        )
    for name in fields:
        value, kind = row[name], _KINDS[name]
        if value is None and name not in ("id", "status"):
            continue
        if not _is(kind, value):
            raise ValueError(f"row.{name}: not a valid {kind} value: {printable(repr(value))[:60]}")
    if row["status"] == "error" and not isinstance(row["error"], str):
        raise ValueError("row.error: a failed row must hold its message")


def _is(kind: str, value) -> bool:
    integer = isinstance(value, int) and not isinstance(value, bool)
    if kind == "id":
        return isinstance(value, str) or (integer and _INT64[0] <= value <= _INT64[1])
    if kind == "status":
        return value in ("executable", "infeasible", "not-found", "error")
    if kind == "bool":
        return isinstance(value, bool)
    if kind == "int":
        return integer and _INT64[0] <= value <= _INT64[1]
    if kind == "uint":
        return integer and 0 <= value < 2**64
    if kind == "float":
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            return False
        return not isinstance(value, int) or abs(value) <= 2**53  # an integer only where a float holds it exactly
    if kind == "str":
        return isinstance(value, str)
    if kind == "points":
        return isinstance(value, list) and all(
            isinstance(p, list) and len(p) == 3 and all(_is("float", x) and math.isfinite(x) for x in p) for p in value
        )
    return False


def lock_folder(out: Path) -> FolderLock:
    """An exclusive flock on ``DIR/batch.lock`` (a regular file, not a link), with this process's id
    in it; ValueError naming the process that holds it. Closing the returned lock removes the file
    and unlocks, so no lock file outlives its batch; one left by a batch that was killed holds a
    process id that no longer runs, is said to be stale, and is taken over (its flock died with it)."""
    path = Path(out) / LOCK
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | os.O_CLOEXEC, 0o644)
        try:
            if _lock(fd, path, out):
                return FolderLock(fd, path)
        except BaseException:
            os.close(fd)
            raise
        os.close(fd)  # the file was removed by the batch that held it: lock the new one


def _lock(fd: int, path: Path, out: Path) -> bool:
    """Lock ``fd``; False when ``path`` no longer names it (removed by its last holder meanwhile)."""
    import fcntl

    if not stat.S_ISREG(os.fstat(fd).st_mode):
        raise InputFileError(f"{path}: not a regular file")
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
        raise ValueError(
            f"{out}: another bezga batch is writing this folder (process {holder or 'unknown'}, "
            f"lock {path}); wait for it to finish or choose another --out"
        ) from None
    try:
        if os.stat(path, follow_symlinks=False).st_ino != os.fstat(fd).st_ino:
            return False
    except FileNotFoundError:
        return False
    stale = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
    if stale and not _running(stale):
        print(
            f"bezga: warning: {printable(str(path))}: a stale lock of process {printable(stale)}, which no longer "
            "runs; taken over",
            file=sys.stderr,
        )
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return True


def _running(pid_text: str) -> bool:
    try:
        os.kill(int(pid_text), 0)
    except (ValueError, OverflowError, ProcessLookupError):
        return False
    except PermissionError:  # someone else's process
        return True
    return True


class FolderLock:
    """The held ``DIR/batch.lock``: ``close()`` removes the file, then unlocks."""

    def __init__(self, fd: int, path: Path):
        self._fd, self.path = fd, path

    def close(self) -> None:
        if self._fd < 0:
            return
        try:
            os.unlink(self.path)
        except OSError:
            pass
        os.close(self._fd)
        self._fd = -1


def _ends_with_newline(path: Path) -> bool:
    with open(path, "rb") as f:
        f.seek(-1, os.SEEK_END)
        return f.read(1) == b"\n"
