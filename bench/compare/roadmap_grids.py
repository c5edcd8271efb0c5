#!/usr/bin/env python3
"""The roadmap grid per preset and a 3.5 m arm: its size, memory and build time, and what queries cost.

    taskset -c 0 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/roadmap_grids.py [--queries 10] [--at 0.03]

Per robot, at its default step (``default_resolution`` of ``bezga.roadmap``: 3 cm up to 0.75 m of reach, scaled
with the reach above it) or at ``--at`` metres:
- the whole grid built at once (every block filled, tool pointing down): lattice points, valid nodes,
  the memory of its tables and the build time ("cold");
- ``--queries`` queries (tool down, no box in the even ones, one box between the ends in the odd ones,
  drawn from a fixed seed: both ends reachable on a shared arm configuration), each answered three
  times by ``bezga.roadmap``: on a new grid of its own ("lazy first": what a query costs as the first
  of its robot, the blocks it reads filled as it reads them; the time it spent filling them and the
  blocks it filled), then twice on the cached grid, the second time "warm" (every block it reads
  already filled): the median and the largest time of each over the queries, the verdicts, and the
  cached grid's memory after them all. A query's first answer less its warm answer is what the
  lazy grid costs it; the cold build plus the warm answer is what the grid built at once would.

"opw-3.5m" is the Fanuc R-2000iB/200R's OPW parameters scaled to a wrist-centre reach of 3.5 m.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import bezga
from bezga import _core
from bezga.roadmap import default_resolution
from bezga.robot import rotation_from_rpy

DOWN = (math.pi, 0.0, 0.0)
SEED = 20261224


def large_arm(reach: float = 3.5) -> bezga.Robot:
    """fanuc-r2000ib-200r's OPW parameters (cpp/src/kinematics/robot_presets.cpp) scaled to this wrist-centre reach."""
    a1, a2, b, c1, c2, c3, c4 = 0.720, -0.225, 0.0, 0.600, 1.075, 1.280, 0.235
    s = reach / (a1 + c2 + math.hypot(c3, a2))
    return bezga.Robot.from_opw(
        a1 * s,
        a2 * s,
        b * s,
        c1 * s,
        c2 * s,
        c3 * s,
        c4 * s,
        offsets=[0, 0, -math.pi / 2, 0, 0, 0],
        lower=np.radians([-180, -60, -132, -360, -125, -360]),
        upper=np.radians([180, 76, 230, 360, 125, 360]),
        name="opw-3.5m",
    )


def configurations(robot: bezga.Robot, rotation: np.ndarray, p: np.ndarray) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rotation, p
    return robot.ik(pose)[1].reshape(4, 2).any(axis=1)


def queries(robot: bezga.Robot, count: int, seed: int = SEED) -> list[bezga.Scenario]:
    """Start and goal uniform in the box of the flange positions of 2000 random configurations, both
    reachable with the tool down on a shared arm configuration and 0.3 of the box's half-diagonal apart."""
    rng = np.random.default_rng(seed)
    lo = np.maximum(robot.lower, -math.pi)
    hi = np.minimum(robot.upper, math.pi)
    flange = np.array([robot.fk(q)[:3, 3] for q in rng.uniform(lo, hi, size=(2000, 6))])
    box_lo, box_hi = flange.min(axis=0), flange.max(axis=0)
    size = np.linalg.norm(box_hi - box_lo) / 2
    rotation = rotation_from_rpy(DOWN)
    out: list[bezga.Scenario] = []
    while len(out) < count:
        a, b = rng.uniform(box_lo, box_hi), rng.uniform(box_lo, box_hi)
        if np.linalg.norm(b - a) < 0.3 * size:
            continue
        if not (configurations(robot, rotation, a) & configurations(robot, rotation, b)).any():
            continue
        obstacles = []
        if len(out) % 2 == 1:
            half = 0.02 * size
            m = (a + b) / 2
            obstacles = [bezga.Box(tuple(m - half), tuple(m + half))]
        out.append(bezga.Scenario(start=tuple(a), goal=tuple(b), rpy=DOWN, obstacles=obstacles, safe_distance=0.01))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--queries", type=int, default=10)
    parser.add_argument("--at", type=float, default=None, help="the grid step, m (default: each robot's default)")
    parser.add_argument("--robots", nargs="*", default=None, help="preset names and/or opw-3.5m (default: all)")
    args = parser.parse_args()
    names = args.robots or [*bezga.Robot.preset_names(), "opw-3.5m"]
    print(
        "| robot | h (m) | points | valid nodes | memory (MB) | cold build (ms) | lazy first: median (ms) "
        "| max (ms) | filling, max (ms) | blocks filled, max | warm: median (ms) | max (ms) | memory after (MB) | verdicts |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for name in names:
        robot = large_arm() if name == "opw-3.5m" else bezga.Robot.preset(name)
        h = args.at or default_resolution(robot)
        grid = _core.build_roadmap_grid(robot._core, rotation_from_rpy(DOWN), h)
        first, warm, fill, filled, codes, last = [], [], [], [], {}, None
        for scene in queries(robot, args.queries):
            t0 = time.perf_counter()
            a = bezga.roadmap(robot, scene, h, cache=False)
            first.append(time.perf_counter() - t0)
            fill.append(a.build_time)
            filled.append(a.blocks_filled)
            codes[a.code] = codes.get(a.code, 0) + 1
            bezga.roadmap(robot, scene, h)
            t0 = time.perf_counter()
            last = bezga.roadmap(robot, scene, h)
            warm.append(time.perf_counter() - t0)
            assert last.code == a.code and np.array_equal(last.path, a.path), name
        print(
            f"| {name} | {h:.4f} | {grid['points']:,} | {grid['valid_nodes']:,} | {grid['bytes'] / 2**20:.1f} "
            f"| {1000 * grid['build_time']:.1f} | {1000 * statistics.median(first):.1f} | {1000 * max(first):.1f} "
            f"| {1000 * max(fill):.1f} | {max(filled)} of {a.grid_blocks} | {1000 * statistics.median(warm):.1f} "
            f"| {1000 * max(warm):.1f} | {last.grid_bytes / 2**20:.1f} "
            f"| {', '.join(f'{c} {n}' for c, n in sorted(codes.items()))} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
