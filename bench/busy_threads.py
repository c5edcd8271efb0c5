"""The seed's run on 1 and 2 threads, with the second core idle or kept busy by a spinning shell.

    .venv/bin/python bench/busy_threads.py --repeat 9            # idle, then core 1 busy
    .venv/bin/python bench/busy_threads.py --repeat 9 --busy-only
    .venv/bin/python bench/busy_threads.py --repeat 9 --busy-only --oversubscribed   # a loop on each core

The run: order 3, Table 3 parameters, 1000 points, robot paper-limited, the seed's line, no
obstacle (the same as bench_plan's SeedRun). The 1- and 2-thread runs alternate so that a change
in the machine's load hits both; medians of --repeat runs, and `uptime` before and after.
The busy loop is `taskset -c 1 sh -c 'while :; do :; done'`, ended by its process id afterwards;
with --oversubscribed, one such loop on each core (0 and 1), so every thread of the run competes.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import time

import bezga


def seed_run_seconds(threads: int) -> float:
    planner = bezga.Planner(
        bezga.Robot.preset("paper-limited"), bezga.Scenario(), bezga.GAConfig(seed=0, threads=threads)
    )
    start = time.perf_counter()
    planner.plan(order=3)
    return time.perf_counter() - start


def measure(repeat: int) -> dict[int, float]:
    times: dict[int, list[float]] = {1: [], 2: []}
    seed_run_seconds(2)  # warm-up
    for _ in range(repeat):
        for threads in (1, 2):
            times[threads].append(seed_run_seconds(threads))
    return {t: statistics.median(v) for t, v in times.items()}


def report(label: str, medians: dict[int, float]) -> None:
    one, two = medians[1], medians[2]
    print(
        f"{label}: 1 thread {one:.3f} s, 2 threads {two:.3f} s, 2 threads / 1 thread = {two / one:.2f} "
        f"(speed-up {one / two:.2f}x)",
        flush=True,
    )


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument("--busy-only", action="store_true")
    parser.add_argument("--oversubscribed", action="store_true", help="a busy loop on core 0 as well as on core 1")
    args = parser.parse_args()
    print(uptime(), flush=True)
    if not args.busy_only:
        report("idle core 1", measure(args.repeat))
    cores = ("0", "1") if args.oversubscribed else ("1",)
    loops = [subprocess.Popen(["taskset", "-c", core, "sh", "-c", "while :; do :; done"]) for core in cores]
    try:
        time.sleep(0.5)
        report("a busy loop on each core" if args.oversubscribed else "core 1 busy", measure(args.repeat))
    finally:
        for loop in loops:
            loop.kill()
            loop.wait()
    print(uptime(), flush=True)


if __name__ == "__main__":
    main()
