#!/usr/bin/env python3
"""Batch throughput: 1,000 short queries through ``bezga.batch.run_batch`` on each engine.

    OMP_WAIT_POLICY=passive python3 bench/bench_batch.py [--queries 1000] [--repeats 3]

Engines, all end to end (journal, results.parquet, no logs), each rep into a fresh folder:
in process one query after the other on the core's OpenMP threads (threads 1 and 2), a process
pool (2 workers, threads=1 per plan), a thread pool (2 threads, threads=1 per plan: the local
default) and Ray tasks on a local Ray started here with num_cpus=2 (ray.init timed on its own,
once). The overhead per task is the Ray run's
time minus the thread pool's, per query, and the round trip of an empty Ray task (median of 200).
Figures are medians over the repetitions, interleaved engine by engine so that the load of the
shared machine falls on all of them alike; the rows of every engine are checked equal.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SETTINGS = """\
orders = [3]
[robot]
preset = "paper-limited"
[scenario]
points = {points}
[ga]
population = {population}
generations = {generations}
"""


def write_queries(path: Path, n: int) -> None:
    """n queries around the seed's workspace, one in four with a box between the end points."""
    rng = np.random.default_rng(7)
    lines = ["id,start_x,start_y,start_z,goal_x,goal_y,goal_z,seed,obstacles"]
    for i in range(n):
        a = rng.uniform((-0.2, -0.2, 0.35), (0.35, 0.3, 0.7))
        b = rng.uniform((-0.2, -0.2, 0.35), (0.35, 0.3, 0.7))
        box = ""
        if i % 4 == 0:
            c = (a + b) / 2
            box = '"' + json.dumps([[*(c - 0.05).round(4).tolist(), *(c + 0.05).round(4).tolist()]]) + '"'
        lines.append(",".join([f"q{i}", *(f"{x:.4f}" for x in (*a, *b)), str(i), box]))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--population", type=int, default=20)
    parser.add_argument("--generations", type=int, default=10)
    parser.add_argument("--points", type=int, default=100)
    parser.add_argument("--no-ray", action="store_true")
    args = parser.parse_args()

    import pyarrow.parquet as pq
    import tomllib

    import bezga
    from bezga.batch import run_batch
    from bezga.io.config import parse_config

    work = Path(tempfile.mkdtemp(prefix="bezga-bench-batch-"))
    queries = work / "queries.csv"
    write_queries(queries, args.queries)
    config = parse_config(
        tomllib.loads(SETTINGS.format(points=args.points, population=args.population, generations=args.generations))
    )
    engines = {
        "inprocess threads=1": ("inprocess", 1),
        "inprocess threads=2": ("inprocess", 2),
        "pool 2 workers": ("pool", 2),
        "threads 2 workers": ("threads", 2),
    }
    ray_init = ray_rt = None
    if not args.no_ray:
        import logging

        import ray

        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
        t0 = time.perf_counter()
        ray.init(
            address="local", num_cpus=2, include_dashboard=False, logging_level=logging.WARNING, log_to_driver=False
        )
        ray_init = time.perf_counter() - t0
        empty = ray.remote(num_cpus=1)(lambda: None)
        ray.get(empty.remote())
        trips = []
        for _ in range(200):
            t0 = time.perf_counter()
            ray.get(empty.remote())
            trips.append(time.perf_counter() - t0)
        ray_rt = statistics.median(trips)
        engines["ray num_cpus=2"] = ("ray", 2)

    load_before = os.getloadavg()[0]
    times: dict[str, list[float]] = {name: [] for name in engines}
    tables = {}
    for rep in range(args.repeats):
        for name, (engine, workers) in engines.items():
            out = work / f"{name.replace(' ', '_')}-{rep}"
            t0 = time.perf_counter()
            run = run_batch(queries, config, out, engine=engine, workers=workers)
            times[name].append(time.perf_counter() - t0)
            assert run.ran == args.queries, run
            tables[name] = pq.read_table(run.results).drop_columns(["time_s"])
    reference = tables["threads 2 workers"]
    for name, table in tables.items():
        if not table.equals(reference):
            print(f"FAIL: the rows of {name} differ from the thread pool's", file=sys.stderr)
            return 1
    failed = sum(s != "ok" for s in reference.column("status").to_pylist())

    print(
        f"bezga {bezga.__version__}, {args.queries} queries ({failed} failed by design of the generator), "
        f"order 3, population {args.population}, generations {args.generations}, points {args.points}, "
        f"paper-limited; {os.cpu_count()} CPUs, OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', '(unset)')}; "
        f"median of {args.repeats}; load average {load_before:.1f} before, {os.getloadavg()[0]:.1f} after"
    )
    base = statistics.median(times["threads 2 workers"])
    print("| engine | wall s (min-max) | queries/s | per query | time vs thread pool |")
    print("|---|---:|---:|---:|---:|")
    for name, ts in times.items():
        m = statistics.median(ts)
        print(
            f"| {name} | {m:.2f} ({min(ts):.2f}-{max(ts):.2f}) | {args.queries / m:.0f} | "
            f"{1e3 * m / args.queries:.2f} ms | {m / base:.2f}x |"
        )
    if ray_init is not None:
        extra = (statistics.median(times["ray num_cpus=2"]) - base) / args.queries
        print(
            f"ray.init(num_cpus=2): {ray_init:.1f} s (once, not in the table); empty-task round trip "
            f"{1e3 * ray_rt:.2f} ms; Ray minus thread pool per query {1e3 * extra:+.3f} ms"
        )
        ray.shutdown()
    print("rows identical across engines (time_s aside): yes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
