"""Time parameterization of the seed's executable path (1000 points): bezga's C++ TOPP-RA against toppra.

    taskset -c 0 .venv/bin/python bench/bench_trajectory.py [--repeat 21]

The path: the seed's order-3 obstacle case (Table 5's box) planned under paper-limited with the executable
objective (Table 3's GA, seed 0), its joint path along the best branch. Same grid (the 1000 points), same
limits (the robot's max_velocity and max_acceleration), same spline (not-a-knot cubic), same discretization
(collocation) for both. bezga: bezga.time_parameterize, including the resampling at 250 Hz. toppra: the
spline, the two constraints, TOPPRA with the seidel solver and compute_parameterization (no resampling).
Medians of --repeat runs, ratio within the same run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

import bezga


def seed_path() -> np.ndarray:
    robot = bezga.Robot.preset("paper-limited")
    scenario = bezga.Scenario(
        start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), obstacles=(bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)),)
    )
    result = bezga.Planner(robot, scenario, bezga.GAConfig(seed=0, objective="executable")).plan(3)
    report = result.analyse(robot, scenario)
    assert report.executable, report.summary()
    return robot, report.joint_angles


def toppra_run(q: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> float:
    import toppra
    import toppra.algorithm
    import toppra.constraint

    s = np.linspace(0.0, 1.0, len(q))
    path = toppra.SplineInterpolator(s, q)
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.column_stack([-velocity, velocity])),
        toppra.constraint.JointAccelerationConstraint(
            np.column_stack([-acceleration, acceleration]),
            discretization_scheme=toppra.constraint.DiscretizationType.Collocation,
        ),
    ]
    instance = toppra.algorithm.TOPPRA(constraints, path, gridpoints=s, solver_wrapper="seidel")
    _, sd, _ = instance.compute_parameterization(0, 0)
    return float(np.sum(2 * np.diff(s) / (sd[1:] + sd[:-1])))


def median_seconds(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=21)
    args = parser.parse_args()
    import toppra

    toppra.setup_logging("WARNING")
    robot, q = seed_path()
    v, a = robot.max_velocity, robot.max_acceleration
    ours = bezga.time_parameterize(robot, q)
    theirs = toppra_run(q, v, a)
    bezga_s = median_seconds(lambda: bezga.time_parameterize(robot, q), args.repeat)
    toppra_s = median_seconds(lambda: toppra_run(q, v, a), args.repeat)
    print(
        f"path: {len(q)} points; duration bezga {ours.optimal_duration:.5f} s, toppra {theirs:.5f} s "
        f"(difference {100 * (ours.optimal_duration / theirs - 1):+.3f}%)"
    )
    print(
        f"bezga.time_parameterize (C++ TOPP-RA + 250 Hz resampling): {bezga_s * 1e3:.3f} ms (median of {args.repeat})"
    )
    print(
        f"toppra (seidel, compute_parameterization):                 {toppra_s * 1e3:.3f} ms (median of {args.repeat})"
    )
    print(f"ratio toppra / bezga: {toppra_s / bezga_s:.1f}x; load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
