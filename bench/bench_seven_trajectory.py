"""Time parameterization of a seven-joint plan: bezga's C++ TOPP-RA over the Panda's seven joints against toppra.

    taskset -c 0 .venv/bin/python bench/bench_seven_trajectory.py [--repeat 21]

The path: the Panda (examples/robots/non-spherical/panda.urdf) planned by RedundantRobot.plan from
(0.45, -0.25, 0.35) to (0.45, 0.25, 0.45) m, tool down, 1000 points, the executable objective (population 30,
30 generations, seed 3, one thread): RedundantPlanResult.joints, (1000, 7). Same grid (the 1000 points), same
limits (the URDF's velocities, accelerations 2.5 x), same spline (not-a-knot cubic), same discretization
(collocation) for both. bezga: bezga.time_parameterize, including the resampling at 250 Hz. toppra: the spline,
the two constraints, TOPPRA with the seidel solver and compute_parameterization (no resampling). Medians of
--repeat runs, both in the same run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np

import bezga

PANDA = Path(__file__).resolve().parents[1] / "examples" / "robots" / "non-spherical" / "panda.urdf"


def seven_path():
    robot = bezga.RedundantRobot.from_urdf(PANDA)
    scenario = bezga.Scenario(start=(0.45, -0.25, 0.35), goal=(0.45, 0.25, 0.45), rpy=(np.pi, 0.0, 0.0), points=1000)
    ga = bezga.GAConfig(population=30, generations=30, seed=3, objective="executable", threads=1)
    result = robot.plan(scenario, ga, order=3)
    assert result.status == "executable", result.reason
    return robot, result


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
    robot, result = seven_path()
    q = result.joints
    v, a = robot.max_velocity, robot.max_acceleration
    ours = result.trajectory(robot)
    theirs = toppra_run(q, v, a)
    bezga_s = median_seconds(lambda: result.trajectory(robot), args.repeat)
    toppra_s = median_seconds(lambda: toppra_run(q, v, a), args.repeat)
    print(
        f"path: {len(q)} points x {q.shape[1]} joints; duration bezga {ours.optimal_duration:.5f} s "
        f"(streamed {ours.duration:.3f} s), toppra {theirs:.5f} s "
        f"(difference {100 * (ours.optimal_duration / theirs - 1):+.3f}%)"
    )
    print(
        f"bezga RedundantPlanResult.trajectory (C++ TOPP-RA + 250 Hz): {bezga_s * 1e3:.3f} ms (median of {args.repeat})"
    )
    print(
        f"toppra (seidel, compute_parameterization):                   {toppra_s * 1e3:.3f} ms (median of {args.repeat})"
    )
    print(f"ratio toppra / bezga: {toppra_s / bezga_s:.1f}x; load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
