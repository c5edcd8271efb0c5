"""Time per pose of a seven-joint arm's sub-arm batch IK (joint 7 held: Robot.ik on all poses at
once, one C++ batch call) on its SIMD kernel and on the scalar closed form (BEZGA_SIMD=scalar,
read on every call), beside the spherical-wrist kernel's on the paper arm, in one run. Used by
bench_redundant_ik.py (the iiwa) and bench_panda_ik.py (the Panda)."""

from __future__ import annotations

import os
import statistics
import time

import numpy as np

import bezga

SPHERICAL_REFERENCE = "paper-limited"


def _median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return statistics.median(times)


def _batch_time(robot, T, repeat, variant=None):
    """CPU time per pose of robot.ik(T), the median of repeat calls, on `variant` (None: the best)."""
    old = os.environ.get("BEZGA_SIMD")
    if variant is not None:
        os.environ["BEZGA_SIMD"] = variant
    try:
        return _median_time(lambda: robot.ik(T), repeat) / len(T)
    finally:
        if old is None:
            os.environ.pop("BEZGA_SIMD", None)
        else:
            os.environ["BEZGA_SIMD"] = old


def _poses(robot, n, seed):
    rng = np.random.default_rng(seed)
    return robot.fk(rng.uniform(robot.lower, robot.upper, size=(n, len(robot.lower))))


def report(arm: bezga.RedundantRobot, n: int, repeat: int) -> None:
    """Print the sub-arm's batch time per pose on the kernel and the scalar path, and the spherical
    kernel's, each on n poses of random in-limit joints."""
    sub = arm.sub_arm()
    sphere = bezga.Robot.preset(SPHERICAL_REFERENCE)
    T_sub, T_sphere = _poses(sub, n, 41), _poses(sphere, n, 42)
    kernel = _batch_time(sub, T_sub, repeat)
    scalar = _batch_time(sub, T_sub, repeat, "scalar")
    spherical = _batch_time(sphere, T_sphere, repeat)
    print(f"  sub-arm (joint 7 held) batch IK, {n} poses, median of {repeat} ({bezga.simd_variant()} kernel):")
    print(f"    kernel {kernel * 1e6:8.3f} us/pose, scalar closed form {scalar * 1e6:8.3f} us/pose")
    print(
        f"    spherical-wrist kernel ({SPHERICAL_REFERENCE}) {spherical * 1e6:8.3f} us/pose: "
        f"the sub-arm's kernel is {kernel / spherical:.2f}x its time"
    )


def _seven_joint_time(arm, T, repeat, variant=None, **given):
    """CPU time per pose of arm.ik(T, **given) (one C++ batch call), the median of repeat calls."""
    old = os.environ.get("BEZGA_SIMD")
    if variant is not None:
        os.environ["BEZGA_SIMD"] = variant
    try:
        return _median_time(lambda: arm.ik(T, **given), repeat) / len(T)
    finally:
        if old is None:
            os.environ.pop("BEZGA_SIMD", None)
        else:
            os.environ["BEZGA_SIMD"] = old


def report_at_value(arm: bezga.RedundantRobot, n: int, repeat: int, scalar_n: int | None = None) -> None:
    """Print the seven-joint batch IK's time per pose at a given redundancy value per pose
    (arm.ik(T, redundancy=values), each pose's own value) and from a reference per pose
    (arm.ik(T, reference=q)), on the SIMD kernels and on the scalar closed form (BEZGA_SIMD=scalar,
    on scalar_n of the poses), beside the spherical-wrist kernel's in the same run, on n poses of
    random in-limit joints."""
    rng = np.random.default_rng(43)
    q = rng.uniform(arm.lower, arm.upper, size=(n, 7))
    T, values = arm.fk(q), arm.redundancy(q)
    m = min(n, scalar_n or n)
    sphere = bezga.Robot.preset(SPHERICAL_REFERENCE)
    spherical = _batch_time(sphere, _poses(sphere, n, 42), repeat)
    at_value = _seven_joint_time(arm, T, repeat, redundancy=values)
    at_value_scalar = _seven_joint_time(arm, T[:m], repeat, "scalar", redundancy=values[:m])
    from_reference = _seven_joint_time(arm, T, repeat, reference=q)
    from_reference_scalar = _seven_joint_time(arm, T[:m], repeat, "scalar", reference=q[:m])
    print(f"  seven-joint batch IK, {n} poses ({m} on the scalar path), median of {repeat} ({bezga.simd_variant()}):")
    for what, kernel, scalar in (
        ("at redundancy= (each pose's own value)", at_value, at_value_scalar),
        ("from reference= (each pose's own q)", from_reference, from_reference_scalar),
    ):
        print(
            f"    {what}: kernel {kernel * 1e6:8.3f} us/pose ({kernel / spherical:.2f}x the spherical kernel), "
            f"scalar closed form {scalar * 1e6:8.3f} us/pose"
        )
    print(f"    spherical-wrist kernel ({SPHERICAL_REFERENCE}), same run {spherical * 1e6:8.3f} us/pose")
