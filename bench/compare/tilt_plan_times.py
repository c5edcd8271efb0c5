#!/usr/bin/env python3
"""Time plan() on chosen queries in one case of the orientation benchmark (orientation_benchmark.py).

    taskset -c 1 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/tilt_plan_times.py c 0 1 2

The case is a, b or c (c: the rotation about the tool axis free and a 5 deg tilt tolerance); the
planner settings are the benchmark's (order 3, population 100, 100 generations, bounds 1 m, the
query's seed, one thread). Prints each query's status, wall time and the start of its reason.
"""

from __future__ import annotations

import argparse
import sys
import time

import orientation_benchmark
from orientation import freedom_keywords
from queries import QUERY_FILE, executable_ga, load, query_scene, timed_plan

import bezga


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case", choices=("a", "b", "c"))
    parser.add_argument("queries", type=int, nargs="+")
    parser.add_argument("--file", default=str(QUERY_FILE))
    args = parser.parse_args()
    header, queries = load(args.file)
    robot = bezga.Robot.preset(header["preset"])
    settings = orientation_benchmark.arguments([])  # the benchmark's own defaults
    for index in args.queries:
        query = queries[index]
        scene = query_scene(query, header, settings.points, **freedom_keywords(args.case))
        start = time.perf_counter()
        result, _ = timed_plan(robot, scene, executable_ga(settings, query.seed), settings.order)
        print(
            f"{index} {args.case} {result.status} {time.perf_counter() - start:.2f} s: {result.reason[:120]}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
