#!/usr/bin/env python3
"""The roadmap over a changing orientation (goal_rpy = rpy + (turn, 0, 0)) on a query set.

    taskset -c 1 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/changing_orientation_answers.py \\
        [--file bench/compare/queries-paper-limited.json] [--turn 30] [--first 100] [--ga]
    ... changing_orientation_answers.py --seed-turns [--ga]   # the paper's A -> B, turned 10..60 deg

Each query of the file through bezga.roadmap twice: at its own fixed orientation, and with the tool
turning by `turn` deg about the roll angle on the way (the orientation layers, docs/roadmap.md).
Prints both verdicts per query, the tallies, the times (the first changing query's, cold grids, and
the medians of the others) and two independent checks: every solvable answer's path, resampled at
the scene's points with the answer's own rotation per vertex (slerp along each edge), must pass
bezga.analyse_path (executable, the tool and links clear of the boxes), and with --ga every
unsolvable verdict is tried by the executable objective's GA at the scene's fixed slerp
(population 30, 40 generations, order 3): an executable path it finds refutes the verdict.
--seed-turns: instead of the file, the paper's A -> B at R = I with goal_rpy turned by 10, 20, 30,
45 and 60 deg about each of roll, pitch and yaw (15 queries).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections import Counter

import numpy as np
from queries import QUERY_FILE, load
from scipy.spatial.transform import Rotation, Slerp

import bezga


def resampled(answer, n: int):
    """The answer's polyline at n points by arc length, with the rotation at each (slerp along its edge)."""
    path = np.asarray(answer.path)
    rotations = np.asarray(answer.orientations).reshape(-1, 3, 3)
    lengths = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    s = np.linspace(0.0, lengths[-1], n)
    points = np.column_stack([np.interp(s, lengths, path[:, k]) for k in range(3)])
    edge = np.clip(np.searchsorted(lengths, s, side="right") - 1, 0, len(path) - 2)
    out = np.empty((n, 3, 3))
    for i, (e, at) in enumerate(zip(edge, s, strict=True)):
        span = lengths[e + 1] - lengths[e]
        t = 0.0 if span <= 0 else min(1.0, (at - lengths[e]) / span)
        out[i] = Slerp([0.0, 1.0], Rotation.from_matrix(rotations[e : e + 2]))(t).as_matrix()
    return points, out


def seed_turns(robot, ga: bool) -> None:
    """The paper's A -> B (Scenario()) with goal_rpy turned about roll, pitch or yaw, through the layers."""
    for degrees in (10, 20, 30, 45, 60):
        for axis, name in enumerate(("roll", "pitch", "yaw")):
            turn = [0.0, 0.0, 0.0]
            turn[axis] = math.radians(degrees)
            scene = bezga.Scenario(goal_rpy=tuple(turn))
            t0 = time.perf_counter()
            answer = bezga.roadmap(robot, scene)
            seconds = time.perf_counter() - t0
            note = ""
            if answer.solvable:
                points, rotations = resampled(answer, scene.points)
                report = bezga.analyse_path(robot, points, orientations=rotations, safe_distance=0.0)
                note = " analysis: " + ("executable" if report.executable else "NOT EXECUTABLE")
            elif ga and answer.code != "unresolved":
                config = bezga.GAConfig(objective="executable", population=60, generations=80, threads=1)
                status = [bezga.Planner(robot, scene, config).plan(order=o).status for o in (3, 5)]
                note = f" GA at the slerp (order 3, 5): {', '.join(status)}"
            print(
                f"{degrees:3d} deg {name:5s} {answer.code:22s} {1000 * seconds:9.1f} ms rounds {answer.rounds:3d}{note}"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--file", default=str(QUERY_FILE))
    parser.add_argument("--turn", type=float, default=30.0, help="deg added to the roll angle at B")
    parser.add_argument("--first", type=int, default=100, help="the first this many queries")
    parser.add_argument("--ga", action="store_true", help="try every unsolvable verdict with the GA")
    parser.add_argument("--seed-turns", action="store_true", help="the paper's A -> B turned about each axis")
    args = parser.parse_args()
    header, queries = load(args.file)
    robot = bezga.Robot.preset(header["preset"])
    if args.seed_turns:
        seed_turns(robot, args.ga)
        return
    fixed_codes, changing_codes, times, verdict_times = Counter(), Counter(), [], []
    failed_checks, refuted, first = [], [], None
    for q in queries[: args.first]:
        goal_rpy = (q.rpy[0] + math.radians(args.turn), q.rpy[1], q.rpy[2])
        scene = bezga.Scenario(
            q.start, q.goal, rpy=q.rpy, points=1000, obstacles=q.boxes, safe_distance=header["safe_distance"]
        )
        changing = bezga.Scenario(
            q.start,
            q.goal,
            rpy=q.rpy,
            goal_rpy=goal_rpy,
            points=1000,
            obstacles=q.boxes,
            safe_distance=header["safe_distance"],
        )
        try:
            t0 = time.perf_counter()
            answer = bezga.roadmap(robot, changing)
            seconds = time.perf_counter() - t0
        except ValueError as e:  # an end the turned orientation cannot reach
            print(f"query {q.index:3d} refused: {e}")
            changing_codes["refused (end out of reach at goal_rpy)"] += 1
            continue
        fixed = bezga.roadmap(robot, scene)
        fixed_codes[fixed.code] += 1
        changing_codes[answer.code] += 1
        if first is None:
            first = seconds
        else:
            (times if answer.solvable else verdict_times).append(seconds)
        note = ""
        if answer.solvable:
            points, rotations = resampled(answer, changing.points)
            report = bezga.analyse_path(
                robot, points, orientations=rotations, obstacles=q.boxes, safe_distance=0.0, clearance_per_point=False
            )
            if not (report.executable and report.arm_clearance > 0):
                failed_checks.append(q.index)
                note = " CHECK FAILED"
        elif args.ga and answer.code != "unresolved":
            ga = bezga.GAConfig(objective="executable", population=30, generations=40, threads=1)
            result = bezga.Planner(robot, changing, ga).plan(order=3)
            if result.status == "executable":
                refuted.append(q.index)
                note = " REFUTED by the GA"
        print(f"query {q.index:3d} fixed {fixed.code:22s} changing {answer.code:22s} {1000 * seconds:8.1f} ms{note}")
    print("fixed:   ", dict(sorted(fixed_codes.items())))
    print("changing:", dict(sorted(changing_codes.items())))
    print(f"solvable answers failing the analysis: {len(failed_checks)} {failed_checks}")
    if args.ga:
        print(f"unsolvable verdicts the GA refuted: {len(refuted)} {refuted}")
    print(f"first changing query {1000 * first:.1f} ms (cold grids)", end="")
    if times:
        print(f"; median solvable {1000 * statistics.median(times):.1f} ms", end="")
    if verdict_times:
        print(f"; median verdict {1000 * statistics.median(verdict_times):.1f} ms", end="")
    print()


if __name__ == "__main__":
    main()
