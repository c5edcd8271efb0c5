#!/usr/bin/env python3
"""plan() on a changing orientation (goal_rpy = rpy + (turn, 0, 0)): over the roadmap's orientation
layers against the GA at the scenario's fixed slerp, on a query set.

    taskset -c 1 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/changing_orientation_plans.py \\
        [--file bench/compare/queries-paper-limited.json] [--turn 30] [--first 30] [--csv out.csv]

Each query of the file with the tool turning by `turn` deg about the roll angle on the way, planned
twice with the benchmarks' settings (the executable objective, order 3, population 100, 100
generations, bounds 1 m, the query's seed, one thread): "before", Planner.plan_without_roadmap (the
GA at the scene's own slerp from a random population: what plan() did before it asked the layers,
bit for bit), and "after", Planner.plan (the layers' verdict, or the GA seeded from their answer with
the slerp fraction as its own curve, then the slerp GA when that finds nothing). Every executable
answer is judged again by result.analyse(robot) (its own orientations) and by its rotations: R(rpy)
at A and R(goal_rpy) at B (within 1e-9), the fraction rising. Prints the tallies, the median times
and the queries executable before but not after (none may be).
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
import time
from collections import Counter
from pathlib import Path

import numpy as np
from queries import QUERY_FILE, executable_ga, load, query_scene

import bezga


def verified(robot, scene, result) -> bool:
    """The answer's analysis under its own orientations is executable, its ends at R(rpy) and R(goal_rpy)."""
    if result.status != "executable":
        return False
    rotations = np.asarray(result.orientations)
    ends = np.allclose(rotations[0], bezga.rotation_from_rpy(scene.rpy), atol=1e-9) and np.allclose(
        rotations[-1], bezga.rotation_from_rpy(scene.goal_rpy), atol=1e-9
    )
    rising = len(result.fraction) == 0 or bool(np.all(np.diff(result.fraction) >= -1e-12))
    return bool(result.analyse(robot).executable) and ends and rising


def planned(robot, scene, ga, order: int, how: str):
    began = time.perf_counter()
    planner = bezga.Planner(robot, scene, ga)
    result = planner.plan(order=order) if how == "after" else planner.plan_without_roadmap(order)
    return result, time.perf_counter() - began


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--file", default=str(QUERY_FILE))
    parser.add_argument("--turn", type=float, default=30.0, help="deg added to the roll angle at B")
    parser.add_argument("--first", type=int, default=30, help="the first this many queries")
    parser.add_argument("--order", type=int, default=3)
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--population", type=int, default=100)
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--bounds", type=float, default=1.0)
    parser.add_argument("--csv", type=Path, default=None, help="one row per query")
    args = parser.parse_args()
    header, queries = load(args.file)
    robot = bezga.Robot.preset(header["preset"])
    tallies = {"before": Counter(), "after": Counter()}
    times = {"before": [], "after": []}
    rows, lost, unverified = [], [], []
    refused = 0
    for q in queries[: args.first]:
        goal_rpy = (q.rpy[0] + math.radians(args.turn), q.rpy[1], q.rpy[2])
        scene = query_scene(q, header, args.points, goal_rpy=goal_rpy)
        ga = executable_ga(args, q.seed)
        try:
            bezga.Planner(robot, scene, ga)
        except ValueError as e:  # an end the turned orientation cannot reach
            print(f"query {q.index:3d} refused: {e}")
            refused += 1
            continue
        row = {"index": q.index}
        for how in ("before", "after"):
            result, seconds = planned(robot, scene, ga, args.order, how)
            tallies[how][result.status] += 1
            ok = verified(robot, scene, result)
            if result.status == "executable":
                times[how].append(seconds)
                if not ok:
                    unverified.append((q.index, how))
            row.update(
                {
                    f"{how}_status": result.status,
                    f"{how}_s": seconds,
                    f"{how}_verified": ok,
                    f"{how}_verdict_code": result.verdict_code,
                    f"{how}_reason": result.reason,
                }
            )
        if row["before_status"] == "executable" and row["after_status"] != "executable":
            lost.append(q.index)
        rows.append(row)
        print(
            f"query {q.index:3d} before {row['before_status']:11s} {1000 * row['before_s']:8.1f} ms   "
            f"after {row['after_status']:11s} {1000 * row['after_s']:8.1f} ms  {row['after_verdict_code']}"
        )
    print(
        f"\n{len(rows)} queries ({refused} refused: an end out of reach at goal_rpy), goal_rpy = rpy + "
        f"({args.turn:g} deg, 0, 0); population {args.population}, {args.generations} generations; {bezga.__version__}"
    )
    print("| plan | executable | infeasible | not-found | median s, executable | median s, all |")
    print("|---|---:|---:|---:|---:|---:|")
    for how in ("before", "after"):
        c = tallies[how]
        every = [r[f"{how}_s"] for r in rows]
        done = f"{statistics.median(times[how]):.2f}" if times[how] else "-"
        print(
            f"| {how} | {c['executable']} | {c['infeasible']} | {c['not-found']} | {done} | "
            f"{statistics.median(every):.2f} |"
        )
    gained = [r["index"] for r in rows if r["after_status"] == "executable" and r["before_status"] != "executable"]
    print(f"executable after, not before: {gained or 'none'}")
    print(f"executable before, not after: {lost or 'none'}")
    print(f"executable answers failing the checks: {unverified or 'none'}")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
