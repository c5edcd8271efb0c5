#!/usr/bin/env python3
"""The seven-joint arm-angle IK (bezga.RedundantRobot) against ik-geo on the iiwa 14 and iiwa 7, one run.

    OMP_NUM_THREADS=1 taskset -c 0 .venv/bin/python bench/bench_redundant_ik.py

For each arm, --n joint vectors uniform in the limits and their poses (robot.fk). First the answers:
per pose, bezga's branches at the pose's own arm angle (robot.ik_details(T, redundancy=psi)); for each
distinct joint 3 among them, ik-geo's solver of the 6R chain left with joint 3 held there (PyPI
`ik-geo`: IK-Geo's spherical-wrist, two-intersecting-axes closed form, as its README names for the
iiwa with q3 fixed; its least-squares answers dropped). Every one of bezga's reachable branches must
be among ik-geo's solutions at its joint 3, within --tolerance rad (each joint modulo 2 pi); poses
near a singularity (a bezga flag) are counted apart. (ik-geo's set at a fixed q3 also holds
solutions at other arm angles: those at the pose's own arm angle must be among bezga's branches.) Then the time per pose (CPU time of the
one thread, medians of --repeat runs): robot.ik on all poses at once (one C++ batch call), robot.ik
one pose per call (with the Python call), and ik-geo's get_ik one call per held joint 3 (with the
Python call; one pose needs one per branch pair, up to four). Then the batch at redundancy= and reference= (each pose's own value, q) on
the SIMD kernel and on the scalar closed form (on --scalar-n poses) beside the spherical-wrist kernel
(sub_arm_timing.py report_at_value), on --sub-arm-n poses. Last (unless --skip-sub-arm), the sub-arm
with joint 7 held (what RedundantRobot.plan solves) in one batch call on its SIMD kernel and on the
scalar closed form, beside the spherical-wrist kernel, on --sub-arm-n poses.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")  # per core: before the core's OpenMP starts
import numpy as np  # noqa: E402
import sub_arm_timing  # noqa: E402

import bezga  # noqa: E402


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return statistics.median(times)


def wrapped(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


def ik_geo_at_q3(robot, q3):
    """IK-Geo's description of the 6R chain joints 1, 2, 4, 5, 6, 7 with joint 3 held at q3: the axes
    h and offsets p at q = (0, 0, q3, 0, 0, 0, 0) from our frames (joint i turns about z of frame
    i-1, times its sign), and the tool's rotation there (poses go in as
    R R_T(0)^T, transposed, bench_offset_wrist_ik.py's reading of its convention)."""
    import ik_geo

    q = np.zeros(7)
    q[2] = q3
    f = robot.frames(q)
    signs = robot.signs
    tool = robot.fk(q)
    free = [0, 1, 3, 4, 5, 6]
    h = [(signs[j] * f[j, :3, 2]).tolist() for j in free]
    # A point on each axis, chosen as IK-Geo's closed form needs: axes 1 and 2 both through the
    # shoulder (frame 1's origin), axes 5, 6 and 7 all through the wrist (frame 5's), so that the
    # offsets between intersecting axes are zero.
    points = [f[k, :3, 3] for k in (1, 1, 3, 5, 5, 5)] + [tool[:3, 3]]
    p = [points[0].tolist()] + [(points[k] - points[k - 1]).tolist() for k in range(1, 7)]
    return ik_geo.Robot.spherical_two_intersecting(h, p), tool[:3, :3]


def compare_at_held_q3(robot, T, psi, tolerance, keep_calls=0):
    """bezga's branches of each pose at its arm angle psi against ik-geo's solutions of the 6R chain
    left with joint 3 held at each branch's joint 3 (the module docstring): counts of bezga's
    branches found among ik-geo's ("found") or not ("missed"), of ik-geo's solutions at the pose's
    arm angle ("theirs_at_angle") and those not among bezga's ("theirs_missed"), and of poses near
    a singularity ("singular", not compared); and up to keep_calls of the ik-geo calls made, for
    timing."""
    sol = robot.ik_details(T, redundancy=psi)
    found = missed = singular = branches = theirs_at_angle = theirs_missed = 0
    geo_calls = []
    for i in range(len(T)):
        rows = sol.reachable[i]
        if sol.singular[i][rows].any():
            singular += 1
            continue
        for q3 in np.unique(np.round(sol.q[i][rows][:, 2], 12)):
            ours = sol.q[i][rows][np.abs(sol.q[i][rows][:, 2] - q3) < 1e-9]
            geo, rotation0 = ik_geo_at_q3(robot, float(ours[0, 2]))
            R = np.ascontiguousarray((T[i, :3, :3] @ rotation0.T).T)
            t = np.ascontiguousarray(T[i, :3, 3])
            if len(geo_calls) < keep_calls:
                geo_calls.append((geo, R, t))
            theirs = np.array([s for s, least_squares in geo.get_ik(R, t) if not least_squares]).reshape(-1, 6)
            # The other way: ik-geo's solutions at this joint 3 whose arm angle is the pose's
            # are among bezga's branches.
            if len(theirs):
                full = np.insert(theirs, 2, ours[0, 2], axis=1)
                same_angle = full[np.abs(wrapped(robot.redundancy(full) - psi[i])) < tolerance]
                for row in same_angle:
                    theirs_at_angle += 1
                    d = np.abs(wrapped(ours - row)).max(axis=1).min()
                    theirs_missed += int(not d < tolerance)
            for row in ours:
                branches += 1
                mine = row[[0, 1, 3, 4, 5, 6]]
                if len(theirs) and np.abs(wrapped(theirs - mine)).max(axis=1).min() < tolerance:
                    found += 1
                else:
                    missed += 1
    counts = {"found": found, "missed": missed, "singular": singular, "branches": branches}
    counts |= {"theirs_at_angle": theirs_at_angle, "theirs_missed": theirs_missed}
    return counts, geo_calls


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--scalar-n", type=int, default=20_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--tolerance", type=float, default=1e-9)
    ap.add_argument("--sub-arm-n", type=int, default=100_000)
    ap.add_argument("--skip-sub-arm", action="store_true", help="leave out the sub-arm's (joint 7 held) times")
    args = ap.parse_args()
    print(f"OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, load {os.getloadavg()}")
    for name in ("iiwa14", "iiwa7"):
        robot = bezga.RedundantRobot.preset(name)
        rng = np.random.default_rng(31)
        q = rng.uniform(robot.lower, robot.upper, size=(args.n, 7))
        T = robot.fk(q)
        psi = robot.redundancy(q)
        counts, geo_calls = compare_at_held_q3(robot, T, psi, args.tolerance, keep_calls=args.scalar_n)
        found, missed, singular, branches = counts["found"], counts["missed"], counts["singular"], counts["branches"]
        theirs_at_angle, theirs_missed = counts["theirs_at_angle"], counts["theirs_missed"]
        batch = median_time(lambda: robot.ik(T, redundancy=psi), args.repeat) / args.n
        m = min(args.scalar_n, args.n)
        one = median_time(lambda: [robot.ik(T[i], redundancy=float(psi[i])) for i in range(m)], args.repeat) / m
        k = len(geo_calls)
        geo_one = median_time(lambda: [g.get_ik(R, t) for g, R, t in geo_calls], args.repeat) / k
        print(
            f"\n{name}: {args.n} poses at their own arm angle, {branches} branches of the poses away from a singularity: "
            f"among ik-geo's solutions at their joint 3 within {args.tolerance:g} rad {found}, not {missed}; "
            f"poses near a singularity (not compared) {singular}; ik-geo's solutions at the pose's arm angle "
            f"{theirs_at_angle}, not among bezga's {theirs_missed}"
        )
        print(f"  bezga robot.ik batch (C++ loop, 8 branches)  {batch * 1e6:9.3f} us/pose")
        print(f"  bezga robot.ik one pose (with the Python call) {one * 1e6:9.3f} us/pose")
        print(f"  ik-geo get_ik one held q3 (with the Python call) {geo_one * 1e6:9.3f} us/call")
        sub_arm_timing.report_at_value(robot, args.sub_arm_n, args.repeat, args.scalar_n)
        if not args.skip_sub_arm:
            sub_arm_timing.report(robot, args.sub_arm_n, args.repeat)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
