"""robot.clearance on the IRB 2400 with its own meshes: the time per configuration of the bounded
search (each mesh's bounding capsules first, FCL only where a pair can be the nearest) against
measuring every mesh-box pair, and the answers of both, which must be equal.

Random configurations within the joint limits, against the four boxes of bench_mesh_distance.py,
then against a cell of a sphere, a torus mesh and a point cloud. "Every pair" is each part
against each box on its own (robot_part_clearances, one box at a time): what robot.clearance
computed before the bound. Run with OMP_NUM_THREADS=1 for one core; times are CPU time.

    OMP_NUM_THREADS=1 .venv/bin/python bench/bench_robot_clearance.py --configurations 2000
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import bezga
from bezga import _core

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
import mesh_shapes  # noqa: E402
from bench_mesh_distance import BOXES  # noqa: E402  (the same four boxes)
from irb2400_meshes import irb2400  # noqa: E402


def _timed(call) -> tuple[float, np.ndarray]:
    """The call's CPU time (s; one thread: on a shared machine less noisy than the wall clock) and its answer."""
    start = time.process_time()
    out = call()
    return time.process_time() - start, out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--configurations", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--points", type=int, default=100_000, help="points of the cell's point cloud")
    args = parser.parse_args()

    robot = irb2400()
    rng = np.random.default_rng(args.seed)
    lower, upper = np.asarray(robot.lower), np.asarray(robot.upper)
    q = lower + rng.random((args.configurations, 6)) * (upper - lower)
    n = args.configurations

    boxes = [_core.Box(b.min, b.max) for b in BOXES]
    t_all, parts = _timed(lambda: np.stack([_core.robot_part_clearances(robot._core, q, [b]) for b in boxes]))
    every_pair = parts.min(axis=(0, 2))
    t_fast, fast = _timed(lambda: robot.clearance(q, BOXES))
    assert np.array_equal(fast, every_pair), "the bounded search differs from every pair"
    print(f"{n} configurations, seed {args.seed}, {len(BOXES)} boxes, one thread")
    print(f"every mesh-box pair: {t_all / n * 1e6:.1f} us per configuration")
    print(f"robot.clearance (bounded): {t_fast / n * 1e6:.1f} us per configuration, the same {n} answers")

    cloud = np.array([0.2, -0.7, 0.6]) + rng.uniform(-0.15, 0.15, (args.points, 3))
    torus = mesh_shapes.torus(np.array([-0.6, -0.5, 1.0]), 0.2, 0.05, 48, 24)
    cell = [
        bezga.Sphere((0.7, 0.5, 1.3), 0.1),
        bezga.Mesh.from_triangles(*torus, "torus"),
        bezga.PointCloud(cloud, 0.02),
    ]
    robot.clearance(q[:1], cell)  # builds the cell once (kept by the scene cache)
    t_cell, with_cell = _timed(lambda: robot.clearance(q, cell))
    print(
        f"robot.clearance against a sphere, a torus ({len(torus[1])} triangles) and "
        f"{args.points} points: {t_cell / n * 1e6:.1f} us per configuration"
    )
    t_both, both = _timed(lambda: robot.clearance(q, [*BOXES, *cell]))
    assert np.array_equal(both, np.minimum(fast, with_cell))
    print(f"robot.clearance against the four boxes and that cell: {t_both / n * 1e6:.1f} us per configuration")
    return 0


if __name__ == "__main__":
    sys.exit(main())
