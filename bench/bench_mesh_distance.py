#!/usr/bin/env python3
"""Exact mesh distance and self-collision of the IRB 2400, against the capsules fitted to its meshes.

    taskset -c 1 env OMP_NUM_THREADS=1 .venv/bin/python bench/bench_mesh_distance.py [--configurations 10000]

The ABB IRB 2400 of examples/robots/ros-industrial/ as Robot.from_urdf imports it with its package
folder: every link is its collision STL mesh, and the roadmap and the GA see the capsules the import
fits to each mesh (robot.fitted_capsules, docs/robot-geometry.md). Over N configurations drawn
uniformly within the joint limits, against four boxes around the arm, per link: the margin =
(mesh distance, FCL BVH) - (fitted capsule distance, the planners' closed form), which a conservative fit keeps
>= 0 (the script fails otherwise); its min, median and max (the median and max over the
configurations where the capsule does not touch a box, where the margin is the capsule's depth
and says nothing of the fit). Then the time per configuration of robot.clearance, robot.self_collision
and the capsules' closed form (robot.arm_clearance), one batch call each over the first
--timed configurations, best of --repeats, OMP_NUM_THREADS as set. Prints markdown for
bench/RESULTS.md.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import bezga
from bezga import _core

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ROOT / "examples" / "robots" / "ros-industrial"
URDF = PACKAGES / "abb_irb2400_support" / "urdf" / "irb2400.urdf"
SRDF = PACKAGES / "abb_irb2400_moveit_config" / "config" / "abb_irb2400.srdf"

BOXES = [
    bezga.Box((0.6, -0.4, 0.0), (1.0, 0.4, 0.5)),  # a table in front
    bezga.Box((-0.5, 0.7, 0.0), (0.5, 0.9, 1.6)),  # a wall to the left
    bezga.Box((-0.9, -0.3, 1.6), (-0.5, 0.3, 2.0)),  # overhead behind
    bezga.Box((0.3, -1.0, 0.8), (0.7, -0.7, 1.2)),  # a fixture to the right
]


# A stand-in for a link left out: a small capsule this far along its frame's z axis, far beyond every box.
FAR = 1000.0


def one_link_robot(meshed: bezga.Robot, link: int) -> bezga.Robot:
    """The same arm without meshes whose link `link` is its fitted capsule and every other link a
    small capsule far away: its robot.arm_clearance (the closed form the planners use) is that one
    capsule's clearance."""
    fitted = meshed.fitted_capsules
    if any(len(capsules) != 1 for capsules in fitted):
        raise SystemExit(f"a link has more than one fitted capsule ({[len(c) for c in fitted]}): not handled")
    far = (np.array([0.0, 0.0, FAR]), np.array([0.0, 0.0, FAR]), 1e-3)
    plain = meshed.with_mesh_arrays([None] * 6)
    return bezga.Robot(plain._core.with_link_capsules([fitted[j][0] if j == link else far for j in range(6)]))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--configurations", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timed", type=int, default=1000, help="configurations in each timed call")
    parser.add_argument("--repeats", type=int, default=3, help="timed calls of each; the best is reported")
    args = parser.parse_args()

    robot = bezga.Robot.from_urdf(URDF, package_dirs=[PACKAGES])
    meshed = robot.with_allowed_collisions(np.zeros((7, 7), dtype=bool))  # every non-adjacent pair checked
    rng = np.random.default_rng(args.seed)
    lower, upper = np.asarray(meshed.lower), np.asarray(meshed.upper)
    q = lower + rng.random((args.configurations, 6)) * (upper - lower)
    boxes = [_core.Box(b.min, b.max) for b in BOXES]
    mesh_parts = _core.robot_part_clearances(meshed._core, q, boxes)[:, :6]
    capsule_parts = np.column_stack([one_link_robot(meshed, j).arm_clearance(q, BOXES) for j in range(6)])
    # The stand-ins measure the very capsules the planners use: their minimum is the meshed arm's capsule clearance.
    assert np.array_equal(capsule_parts.min(axis=1), meshed.arm_clearance(q, BOXES)), "the capsule stand-ins differ"
    margin = mesh_parts - capsule_parts
    touching = capsule_parts <= 0  # the capsule touches a box: the margin is its depth
    print(f"{args.configurations} configurations, seed {args.seed}, {len(BOXES)} boxes; margin = mesh - capsule (mm)")
    print()
    print("| link | triangles | capsule radius (m) | min margin | median margin | max margin | capsule touches |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for j, ((_, triangles), fitted) in enumerate(zip(meshed.link_meshes, meshed.fitted_capsules)):
        m = margin[~touching[:, j], j]
        median, largest = (f"{np.median(m) * 1e3:.1f}", f"{m.max() * 1e3:.1f}") if len(m) else ("-", "-")
        print(
            f"| {j + 1} | {len(triangles)} | {fitted[0][2]:.3f} | {margin[:, j].min() * 1e3:.3f} | "
            f"{median} | {largest} | {int(touching[:, j].sum())} |"
        )
    assert margin.min() >= -1e-9, f"a fitted capsule is closer than its mesh by {-margin.min():.3g} m"
    print()
    print(f"The margin is never negative: smallest {margin.min():.3g} m.")

    timed = q[: args.timed]
    print()
    for name, call in (
        ("robot.clearance", lambda: meshed.clearance(timed, BOXES)),
        ("robot.self_collision", lambda: meshed.self_collision(timed)),
        ("robot.arm_clearance (fitted capsules, closed form)", lambda: meshed.arm_clearance(timed, BOXES)),
    ):
        best = min(_timed(call) for _ in range(args.repeats))
        print(f"- {name}: {best / len(timed) * 1e6:.1f} us per configuration")
    collides = meshed.self_collision(q)
    print(f"- self-collision with no allowed pairs: {int(collides.sum())} of {args.configurations} configurations")
    with_srdf = bezga.Robot.from_urdf(URDF, package_dirs=[PACKAGES], srdf=SRDF)
    print(f"- self-collision with the SRDF's allowed pairs: {int(with_srdf.self_collision(q).sum())}")
    return 0


def _timed(call) -> float:
    start = time.perf_counter()
    call()
    return time.perf_counter() - start


if __name__ == "__main__":
    raise SystemExit(main())
