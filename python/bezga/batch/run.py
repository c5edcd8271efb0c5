"""``bezga batch``: plan every query of a table under shared settings, resumably, on an engine."""

from __future__ import annotations

import contextlib
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ..io.config import RunConfig, load_config
from ..io.files import printable
from .engines import make_engine
from .journal import Journal, lock_folder, write_results
from .plan import BatchSettings
from .progress import BatchProgress
from .queries import QueryTableError, read_queries

__all__ = ["BatchRun", "run_batch"]


@dataclass
class BatchRun:
    """What one ``run_batch`` did. On Ctrl-C it rides on the KeyboardInterrupt as ``.batch_run``."""

    out: Path
    results: Path
    queries: int  # rows in the table
    written: int  # rows in results.parquet
    ran: int  # queries run now
    skipped: int  # queries already in the journal
    failed: int  # rows with status "error", in results.parquet
    engine: str
    wall_time: float
    interrupted: bool = False
    journal_problems: tuple[str, ...] = ()  # journal lines skipped ("file:line: reason"); their queries ran again


def run_batch(
    queries,
    settings,
    out,
    *,
    engine: str = "local",
    workers: int | None = None,
    address: str | None = None,
    quiet: bool = True,
    retry_failed: bool = False,
) -> BatchRun:
    """Plan the queries table ``queries`` (a .csv or .parquet path) under ``settings`` (a run file's
    path or a RunConfig) into the folder ``out``.

    Bad input as a whole (settings, table shape, engine options) raises before anything is written
    (ConfigError, QueryTableError, ValueError, FileNotFoundError); a bad row is that row's error.
    A rerun skips every query already in the folder's journal, failed ones included (their error
    does not change unless the query or the settings do); ``retry_failed`` plans those again.
    """
    t0 = time.perf_counter()
    config = (
        settings if isinstance(settings, RunConfig) else load_config(settings, check_reach=False)
    )  # each query's own ends are checked
    base = BatchSettings.from_config(config)
    table, id_type = read_queries(queries)
    if base.order is None and "order" not in table[0].cells:
        raise QueryTableError(
            f"{queries}: missing column 'order' (the settings list several orders: "
            f"{', '.join(map(str, config.orders))}; give one there or an order per query)"
        )
    runner = make_engine(engine, workers=workers, address=address)  # Ray missing: refused here, nothing written
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with contextlib.closing(lock_folder(out)):  # one batch per folder at a time
        return _run(out, config, base, table, id_type, runner, quiet, t0, retry_failed)


def _run(
    out: Path,
    config,
    base: BatchSettings,
    table,
    id_type: str,
    runner,
    quiet: bool,
    t0: float,
    retry_failed: bool = False,
) -> BatchRun:
    digest = base.digest()
    keys = [q.key(digest) for q in table]
    journal = Journal(out, base.fields)
    for q, key in zip(table, keys):  # a valid row under another query's key (ids swapped by hand): run it again
        row = journal.done.get(key)
        if row is not None and row["id"] != q.id:
            journal.problems.append(
                f"{journal.path}: the row for id {printable(repr(q.id))[:40]} holds id "
                f"{printable(repr(row['id']))[:40]}"
            )
            del journal.done[key]
    for problem in journal.problems:
        print(f"bezga: warning: {printable(problem)}; skipped, that query runs again", file=sys.stderr)

    def done(key: str) -> bool:
        return key in journal.done and not (retry_failed and journal.done[key].get("status") == "error")

    todo = [q for q, key in zip(table, keys) if not done(key)]
    key_of = {q.index: key for q, key in zip(table, keys)}
    progress = BatchProgress(
        len(table), done=len(table) - len(todo), quiet=quiet, failed=_failed(journal, [k for k in keys if done(k)])
    )
    try:
        with journal, progress, contextlib.closing(runner.run(base, todo)) as rows:
            for query, row in rows:
                journal.record(key_of[query.index], row)
                progress.advance(row)
    except BaseException as exc:  # Ctrl-C, SIGTERM (see bezga.cli) or a failure: keep what finished
        run = _finish(out, base, table, keys, journal, id_type, runner, progress, len(todo), t0, True)
        if isinstance(exc, KeyboardInterrupt):
            exc.batch_run = run  # type: ignore[attr-defined]  # the CLI reports what was kept (bezga.cli)
        raise
    return _finish(out, base, table, keys, journal, id_type, runner, progress, len(todo), t0, False)


def _finish(
    out, base: BatchSettings, table, keys, journal, id_type, runner, progress, todo: int, t0: float, interrupted: bool
) -> BatchRun:
    path, written = write_results(out, table, keys, journal.done, id_type, base.fields)
    return BatchRun(
        out=out,
        results=path,
        queries=len(table),
        written=written,
        ran=progress.ran,
        skipped=len(table) - todo,
        failed=_failed(journal, keys),
        engine=runner.name,
        wall_time=time.perf_counter() - t0,
        interrupted=interrupted,
        journal_problems=tuple(journal.problems),
    )


def _failed(journal, keys) -> int:
    """Rows of this table in the journal whose query failed (status "error")."""
    return sum(journal.done[k].get("status") == "error" for k in keys if k in journal.done)
