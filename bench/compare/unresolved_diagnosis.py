#!/usr/bin/env python3
"""Why the roadmap left queries `unresolved`, and what passing the wrist singularity straight decides.

    taskset -c 0 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/unresolved_diagnosis.py

Queries: the second set's tool-sideways 28, 53 and 63 (bench/compare/queries-paper-limited-down.json)
and the IRB 2400's `unresolved` queries of roadmap_grids.py (six queries, tool down, its default step).
Per query, without the crossing (``cross_singularity=False``: the answer before it) and after
``max_rounds`` = 1, 2, 5, 10, 20 and 40 rounds: the last path the check refused, resampled at the
scene's points and walked by ``bezga.analyse_path``: where its best stretch breaks, the joint that
steps most there (its step against the limit) and |sin θ5| at the break, i.e. how near the wrist
singularity the check refused it. Then the answer with the crossing (the default): code, time,
and for a solvable answer the analysis of its polyline (executable, the smallest |sin θ5| along it).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
from queries import load, query_scene
from roadmap_grids import queries as grid_queries

import bezga

HERE = Path(__file__).resolve().parent
SECOND_SET = HERE / "queries-paper-limited-down.json"


def resampled(path: np.ndarray, count: int) -> np.ndarray:
    """The polyline at `count` points equally spaced in arc length (what the roadmap's check walks)."""
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    at = np.concatenate([[0.0], np.cumsum(steps)])
    s = np.linspace(0.0, at[-1], count)
    return np.stack([np.interp(s, at, path[:, k]) for k in range(3)], axis=1)


def break_of(robot, scene, path) -> str:
    """Where the analysis of a refused path breaks: the sample, the joint that steps most, |sin θ5|."""
    points = resampled(path, scene.points)
    a = bezga.analyse_path(robot, points, rpy=scene.rpy, obstacles=scene.obstacles)
    if a.executable:
        return "passes the analysis"
    first, last = a.stretch
    at = last if first == 0 else first
    q = a.joint_angles[at]
    # The branch's IK at the next sample, nearest the walked angles: which joint would have to jump.
    nxt = min(last + 1, scene.points - 1) if first == 0 else max(first - 1, 0)
    pose = np.eye(4)
    pose[:3, :3] = bezga.rotation_from_rpy(scene.rpy)
    pose[:3, 3] = points[nxt]
    solutions, valid = robot.ik(pose, reference=q)
    steps = np.abs(solutions - q)
    steps[~valid] = np.inf
    best = int(np.argmin(steps.max(axis=1)))
    joint = int(np.argmax(steps[best]))
    return (
        f"stretch {first}-{last} of {scene.points}; at the break |sin θ5| {abs(math.sin(q[4])):.4f}, "
        f"joint {joint + 1} steps {steps[best, joint]:.3f} rad (limit {a.max_joint_step:.4f})"
    )


def diagnose(name: str, robot, scene) -> None:
    print(f"### {name}")
    for rounds in (1, 2, 5, 10, 20, 40):
        r = bezga.roadmap(robot, scene, max_rounds=rounds, cross_singularity=False)
        if r.code != "unresolved":
            print(f"- max_rounds {rounds}: {r.code}")
            continue
        print(f"- max_rounds {rounds}: last refused path: {break_of(robot, scene, r.path)}")
    before = bezga.roadmap(robot, scene, cross_singularity=False)
    print(f"- before (no crossing): {before.code} in {1000 * before.time:.0f} ms: {before.reason}")
    t0 = time.perf_counter()
    after = bezga.roadmap(robot, scene)
    seconds = time.perf_counter() - t0
    line = f"- with the crossing: {after.code} in {1000 * seconds:.0f} ms"
    if after.solvable:
        a = bezga.analyse_path(robot, resampled(after.path, scene.points), rpy=scene.rpy, obstacles=scene.obstacles)
        line += (
            f"; analyse_path: executable {a.executable}, smallest |sin θ5| {a.wrist_margin:.2e}, "
            f"largest step {a.largest_step:.4f} of {a.max_joint_step:.4f} rad; {after.reason}"
        )
    else:
        line += f": {after.reason}"
    print(line, flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--second", type=int, nargs="*", default=[28, 53, 63], help="second-set query indices")
    parser.add_argument("--grid-robot", default="abb-irb2400")
    parser.add_argument("--grid-queries", type=int, default=6)
    args = parser.parse_args()
    header, second = load(SECOND_SET)
    robot = bezga.Robot.preset(header["preset"])
    for query in second:
        if query.index in args.second:
            diagnose(f"second set, query {query.index}", robot, query_scene(query, header, 1000))
    arm = bezga.Robot.preset(args.grid_robot)
    for i, scene in enumerate(grid_queries(arm, args.grid_queries)):
        if bezga.roadmap(arm, scene, cross_singularity=False).code == "unresolved":
            diagnose(f"{args.grid_robot}, roadmap_grids.py query {i}", arm, scene)


if __name__ == "__main__":
    main()
