"""Where the queries run: threads or worker processes on this machine, or Ray tasks.

Every engine yields ``(query, row)`` as results finish, in whatever order they finish; the caller
puts the rows back in the table's order. Every engine runs the same function (bezga.batch.plan), so
the rows are the same whatever the engine: only ``time_s`` differs.

The local default is a pool of threads in this process, one OpenMP thread per plan (the core
releases the GIL while it plans). Measured on this 2-core machine for short queries
(bench/bench_batch.py, bench/RESULTS.md): one query after the other on the core's two OpenMP
threads collapses when the machine is shared (libgomp's spinning threads wait for a core), and a
pool of processes pays a start-up of about a second; the thread pool has neither cost.
"""

from __future__ import annotations

import errno
import logging
import os
import signal
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from dataclasses import replace
from functools import partial

from . import plan as _plan
from .plan import BatchSettings
from .queries import Query

__all__ = [
    "ENGINES",
    "MAX_WORKERS",
    "InProcessEngine",
    "ProcessPoolEngine",
    "RayEngine",
    "ThreadPoolEngine",
    "WorkerStartError",
    "make_engine",
]

ENGINES = ("local", "ray")
"""The engines of ``bezga batch --engine``; ``make_engine`` also takes "pool", "threads" and "inprocess"."""

Rows = Iterator[tuple[Query, dict]]


MAX_WORKERS = 1024
"""The most workers a batch starts on this machine, the bound the GA's threads have too."""


def make_engine(name: str, *, workers: int | None = None, address: str | None = None):
    """``local`` (the thread pool; one worker: in process), ``threads``, ``pool``, ``inprocess`` or ``ray``."""
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= MAX_WORKERS
    ):
        raise ValueError(f"workers must be an integer between 1 and {MAX_WORKERS}, got {workers!r}")
    if address is not None and name != "ray":
        raise ValueError(f"address is for the ray engine only, got engine {name!r}")
    if address is not None and workers is not None:
        raise ValueError(
            f"workers is for this machine (or a local Ray), got {workers} with address {address!r}: "
            "a cluster's queries run on all its CPUs"
        )
    if name == "local":
        name = "inprocess" if workers == 1 else "threads"
    if name == "pool":
        return ProcessPoolEngine(workers or os.cpu_count() or 1)
    if name == "inprocess":
        return InProcessEngine(threads=workers or 0)
    if name == "threads":
        return ThreadPoolEngine(workers or os.cpu_count() or 1)
    if name == "ray":
        return RayEngine(address=address, workers=workers)
    raise ValueError(f"engine must be one of {', '.join(ENGINES)} (or pool, threads, inprocess), got {name!r}")


def chunks(queries: list[Query], workers: int, largest: int) -> list[list[Query]]:
    """Small pieces of work: a few per worker for balance, no more than ``largest`` queries each."""
    size = max(1, min(largest, len(queries) // (4 * max(1, workers))))
    return [queries[i : i + size] for i in range(0, len(queries), size)]


class InProcessEngine:
    """One query after the other in this process, each plan on ``threads`` OpenMP threads (0: OpenMP's default)."""

    name = "inprocess"

    def __init__(self, threads: int = 0):
        self.threads = threads

    def run(self, settings: BatchSettings, queries: list[Query]) -> Rows:
        settings = replace(settings, threads=self.threads)
        for query in queries:
            yield query, _plan.plan_query(settings, query)


class ThreadPoolEngine:
    """``workers`` threads in this process, each plan on one OpenMP thread (the core releases the GIL)."""

    name = "threads"
    largest_chunk = 1  # a future per query costs microseconds; Ctrl-C then waits for one query per thread

    def __init__(self, workers: int):
        self.workers = workers

    def run(self, settings: BatchSettings, queries: list[Query]) -> Rows:
        if not queries:
            return
        pool = ThreadPoolExecutor(self.workers, thread_name_prefix="bezga-batch")
        task = partial(_plan.plan_chunk, replace(settings, threads=1))
        yield from _pooled(pool, task, chunks(queries, self.workers, self.largest_chunk), self.workers)


class WorkerStartError(ValueError):
    """The machine refused to start a worker (a thread or a process): a limit on processes is lower than ``workers``."""


def _submit(pool, task, piece: list[Query], workers: int):
    """``pool.submit``, with a worker the machine cannot start reported as a ``workers`` that is too high."""
    try:
        return pool.submit(task, piece)
    except (RuntimeError, OSError) as error:
        if isinstance(error, OSError) and error.errno not in (errno.EAGAIN, errno.ENOMEM):
            raise
        if isinstance(error, RuntimeError) and "can't start new thread" not in str(error):
            raise
        started = len(getattr(pool, "_threads", ()) or getattr(pool, "_processes", None) or ())
        raise WorkerStartError(
            f"workers {workers} is more than this machine starts: it refused worker {started + 1} ({error}; a limit on "
            f"processes or threads, `ulimit -u` or a pids cgroup, is lower); set --workers to at most {max(1, started)}"
        ) from None


def _pooled(pool, task, pieces: list[list[Query]], workers: int) -> Rows:
    """``task(piece)`` for every piece on an executor, ``(query, row)`` as pieces finish; then its shutdown."""
    try:
        pending = {_submit(pool, task, piece, workers): piece for piece in pieces}
        for future in as_completed(pending):
            yield from zip(pending[future], future.result())
    finally:  # Ctrl-C or the caller stopped: drop what has not started, let the pieces running end
        pool.shutdown(wait=True, cancel_futures=True)


class ProcessPoolEngine:
    """A pool of ``workers`` processes (forkserver: no fork of a process that has OpenMP threads)."""

    name = "pool"
    largest_chunk = 8  # each task costs a message each way; Ctrl-C waits for the chunks running

    def __init__(self, workers: int):
        self.workers = workers

    def run(self, settings: BatchSettings, queries: list[Query]) -> Rows:
        import multiprocessing

        if not queries:
            return
        settings = replace(settings, threads=1)
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(["bezga.batch.plan"])  # imported once in the server, not per worker
        pool = ProcessPoolExecutor(self.workers, mp_context=context, initializer=_start_worker, initargs=(settings,))
        yield from _pooled(pool, _worker_chunk, chunks(queries, self.workers, self.largest_chunk), self.workers)


_worker_settings: BatchSettings | None = None


def _start_worker(settings: BatchSettings) -> None:
    global _worker_settings
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle: it stops the pool
    _worker_settings = settings


def _worker_chunk(queries: list[Query]) -> list[dict]:
    assert _worker_settings is not None, "the pool's initializer (_start_worker) sets the settings"
    return _plan.plan_chunk(_worker_settings, queries)


class RayEngine:
    """Each chunk of queries is a Ray task (num_cpus=1, threads=1 per plan).

    ``address`` connects to a running cluster ("auto", "ray://host:10001", ...); without it a local
    Ray is started with ``workers`` CPUs (default: all) and shut down at the end. A Ray already
    initialised in this process is used as it is and left running.
    """

    name = "ray"
    largest_chunk = 32

    def __init__(self, address: str | None = None, workers: int | None = None):
        import importlib.util

        # Checked here, before run_batch makes the folder: without Ray nothing is written (docs/batch.md).
        if importlib.util.find_spec("ray") is None:
            raise ValueError("--engine ray needs Ray: pip install 'bezga[ray]' (or 'ray[default]')")
        self.address, self.workers = address, workers

    def run(self, settings: BatchSettings, queries: list[Query]) -> Rows:
        import ray

        if not queries:
            return
        started = not ray.is_initialized()
        if started:
            os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # a batch run sends nothing home
            options: dict = dict(logging_level=logging.WARNING, log_to_driver=False)
            if self.address is not None:
                ray.init(address=self.address, **options)
            else:
                # "local": a new Ray of our own, even where `ray start` left a cluster on this machine
                ray.init(
                    address="local", num_cpus=self.workers or os.cpu_count() or 1, include_dashboard=False, **options
                )
        pending: dict = {}
        try:
            task = ray.remote(num_cpus=1)(_plan.plan_chunk)
            shared = ray.put(replace(settings, threads=1))
            cpus = int(ray.cluster_resources().get("CPU", 1))
            pending = {task.remote(shared, chunk): chunk for chunk in chunks(queries, cpus, self.largest_chunk)}
            while pending:  # whatever finished within a tenth of a second, in one call
                finished, _ = ray.wait(list(pending), num_returns=len(pending), timeout=0.1)
                for ref in finished:
                    chunk = pending.pop(ref)
                    yield from zip(chunk, ray.get(ref))
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)
            if started:
                ray.shutdown()
