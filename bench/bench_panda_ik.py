#!/usr/bin/env python3
"""The Panda's closed form at a fixed joint 7 against ik-geo, one run.

    cmake -S . -B build/bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DBEZGA_BUILD_BENCH=ON
    cmake --build build/bench --target bench_panda_ik
    OMP_NUM_THREADS=1 taskset -c 0 .venv/bin/python bench/bench_panda_ik.py

bench/bench_panda_ik.cpp makes the poses (joint vectors uniform in Franka's limits, seed 25) and
writes bezga's branches (cpp/src/kinematics/ik_panda.hpp, solve_panda_at_q7). ik-geo (PyPI
`ik-geo`, IK-Geo's Rust solvers) gets the same 6R chain at each pose's q7: read from the flange
back, axes 6 and 5 meet and axes 3, 2, 1 meet, its `spherical_two_intersecting` family, so the
chain goes in reversed (the base pose in the flange frame; joint k of the reversed chain is joint
7 - k about the negated axis, so the angles are the same). First the answers, on --n poses with
q7 random: per pose the branch counts and the solution sets, each solution of one within
--tolerance rad (each joint modulo 2 pi) of one of the other's; ik-geo's least-squares answers are
dropped, and poses where bezga flags a branch singular are counted apart. Then the time per pose
at one q7 (--q7) on --timing-n poses: bezga's C++ loop (the program's median of --repeat runs),
and ik-geo's get_ik, one Python call per pose (CPU time of the one thread, median of --repeat runs).
First of all, the Panda URDF's batch at a given q7 (RedundantRobot.ik(T, redundancy=q7) on the SIMD
kernel) against ik-geo on --n poses, and its time per pose at redundancy= and reference= on the
kernel and on the scalar closed form beside the spherical-wrist kernel (sub_arm_timing.py
report_at_value); --batch-only stops there. Last, the Panda URDF's sub-arm (joint 7 held at 0, what
RedundantRobot.plan solves) in one batch call on its SIMD kernel and on the scalar closed form,
beside the spherical-wrist kernel (sub_arm_timing.py), on --sub-arm-n poses.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np  # noqa: E402
import sub_arm_timing  # noqa: E402

import bezga  # noqa: E402

PANDA_URDF = Path(__file__).resolve().parent.parent / "examples/robots/non-spherical/panda.urdf"

# Franka's modified D-H table (cpp/src/kinematics/ik_panda.hpp, docs/panda-ik.md): link i is
# Rx(alpha) Tx(a) Rz(q) Tz(d); the flange is Tz(0.107) after link 7.
A = [0, 0, 0, 0.0825, -0.0825, 0, 0.088]
D = [0.333, 0, 0.316, 0, 0.384, 0, 0]
ALPHA = [0, -math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2, math.pi / 2, math.pi / 2]
FLANGE_D = 0.107


def link(i, q):
    ca, sa, ct, st = math.cos(ALPHA[i]), math.sin(ALPHA[i]), math.cos(q), math.sin(q)
    return np.array(
        [[ct, -st, 0, A[i]], [ca * st, ca * ct, -sa, -sa * D[i]], [sa * st, sa * ct, ca, ca * D[i]], [0, 0, 0, 1.0]]
    )


def frames(q):
    """The 7 link frames and the flange pose at q."""
    t = np.eye(4)
    out = []
    for i in range(7):
        t = t @ link(i, q[i])
        out.append(t.copy())
    flange = np.eye(4)
    flange[2, 3] = FLANGE_D
    return out, t @ flange


def reversed_robot(q7):
    """ik-geo's description (axes h, offsets p at q = 0, IK-Geo's convention) of joints 1-6 at q7,
    reversed, in the flange frame, and the flange rotation at q = 0 (its tool frame is its base's)."""
    import ik_geo

    f, flange = frames([0, 0, 0, 0, 0, 0, q7])
    rf, pf = flange[:3, :3], flange[:3, 3]
    points = [f[i][:3, 3] for i in range(6)]
    points[2] = points[2] - D[2] * f[2][:3, 2]  # axis 3's point at the shoulder, where axes 1-3 meet
    o = [rf.T @ (points[i] - pf) for i in range(6)]
    h = [rf.T @ f[i][:3, 2] for i in range(6)]
    base = rf.T @ (-pf)
    axes = [(-h[5 - k]).tolist() for k in range(6)]
    offsets = [o[5].tolist()] + [(o[5 - k] - o[6 - k]).tolist() for k in range(1, 6)] + [(base - o[0]).tolist()]
    return ik_geo.Robot.spherical_two_intersecting(axes, offsets), rf


def ik_geo_input(pose, rf):
    """The rotation and position ik-geo's get_ik takes for the flange pose (its rotation goes in
    transposed, the row-major reading of its binding; checked against its forward_kinematics)."""
    inverse = np.linalg.inv(pose)
    return np.ascontiguousarray((inverse[:3, :3] @ rf).T), np.ascontiguousarray(inverse[:3, 3])


def ik_geo_solutions(robot, rotation, position):
    exact = [s for s, least_squares in robot.get_ik(rotation, position) if not least_squares]
    return np.array([[s[5 - j] for j in range(6)] for s in exact]).reshape(-1, 6)


def wrapped(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


def covered(a, b, tolerance):
    """Every row of a within tolerance (each joint modulo 2 pi) of some row of b."""
    if len(a) == 0:
        return True
    if len(b) == 0:
        return False
    d = np.abs(wrapped(a[:, None, :] - b[None, :, :])).max(axis=2)
    return bool((d.min(axis=1) < tolerance).all())


def set_distance(a, b):
    """The largest distance (rad, each joint modulo 2 pi) from a solution of one set to the other set."""
    d = np.abs(wrapped(a[:, None, :] - b[None, :, :])).max(axis=2)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def pose_error(pose, solutions, q7):
    """The largest entry of |FK(s) - pose| over the 6-joint solutions at q7."""
    return max(float(np.abs(frames([*s, q7])[1] - pose).max()) for s in solutions)


def distinct(rows, tolerance):
    kept = []
    for r in rows:
        if not any(np.abs(wrapped(r - k)).max() < tolerance for k in kept):
            kept.append(r)
    return len(kept)


def read_dump(path):
    """Per pose: joints (7), pose (4x4), branches (k x 7), flags (k)."""
    poses = []
    for line in Path(path).read_text().splitlines():
        v = line.split()
        q = np.array([float(x) for x in v[:7]])
        pose = np.array([float(x) for x in v[7:23]]).reshape(4, 4)
        count = int(v[23])
        rest = np.array([float(x) for x in v[24:]]).reshape(count, 8)
        poses.append((q, pose, rest[:, :7], rest[:, 7].astype(int)))
    return poses


def run(binary, *args):
    out = subprocess.run([str(binary), *map(str, args)], check=True, capture_output=True, text=True).stdout
    return out.strip()


def check_batch_against_ik_geo(arm, n, tolerance):
    """The Panda URDF's batch IK at each pose's own q7 (RedundantRobot.ik_details(T, redundancy=q7),
    one call, on the SIMD kernel) against ik-geo's solutions at that q7, on n poses of random
    in-limit joints (the URDF arm's angles are Franka's, its world pose the flange's in
    panda_link0): per pose the reachable branches' joints 1-6 and ik-geo's exact solutions, each
    within tolerance of one of the other's. The batch does not flag the Panda's singular poses (as
    RedundantRobot.ik does not), so poses that differ are listed with both sets' pose errors."""
    rng = np.random.default_rng(26)
    q = rng.uniform(arm.lower, arm.upper, size=(n, 7))
    T = arm.fk(q)
    sol = arm.ik_details(T, redundancy=q[:, 6])
    same = 0
    differing = []
    for i in range(n):
        ours = sol.q[i][sol.reachable[i]][:, :6]
        robot, rf = reversed_robot(q[i, 6])
        theirs = ik_geo_solutions(robot, *ik_geo_input(T[i], rf))
        if covered(ours, theirs, tolerance) and covered(theirs, ours, tolerance):
            same += 1
        elif len(ours) and len(theirs):
            differing.append(
                (set_distance(ours, theirs), pose_error(T[i], ours, q[i, 6]), pose_error(T[i], theirs, q[i, 6]))
            )
        else:
            differing.append((math.inf, len(ours), len(theirs)))
    print(f"  {n} poses at their own q7: solution sets within {tolerance:g} rad: same {same}, differ {n - same}")
    for distance, ours_error, theirs_error in sorted(differing, reverse=True)[:10]:
        print(
            f"  differing pose: sets {distance:.2e} rad apart; pose error of bezga's {ours_error:.1e}, of ik-geo's {theirs_error:.1e}"
        )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default="build/bench/bench/bench_panda_ik")
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--timing-n", type=int, default=20_000)
    ap.add_argument("--q7", type=float, default=0.5)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--tolerance", type=float, default=1e-9)
    ap.add_argument("--sub-arm-n", type=int, default=100_000)
    ap.add_argument(
        "--batch-only",
        action="store_true",
        help="only the URDF arm's batch IK at a given q7 (its ik-geo check and its times), not the C++ program's runs",
    )
    args = ap.parse_args()
    import ik_geo  # noqa: F401  (fail early when it is not installed)

    print(f"load {os.getloadavg()}")
    arm = bezga.RedundantRobot.from_urdf(str(PANDA_URDF))
    print("Panda URDF, the batch at each pose's q7 (RedundantRobot.ik(T, redundancy=q7), SIMD kernel) against ik-geo:")
    check_batch_against_ik_geo(arm, args.n, args.tolerance)
    sub_arm_timing.report_at_value(arm, args.sub_arm_n, args.repeat, args.timing_n)
    if args.batch_only:
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        dump = Path(tmp) / "answers.txt"
        run(args.binary, "--n", args.n, "--repeat", 1, "--dump", dump)
        poses = read_dump(dump)
        same = differ = singular = 0
        count_same = count_differ = 0
        fk_error = 0.0
        counts = {}
        differing = []
        for q, pose, ours, flags in poses:
            fk_error = max(fk_error, float(np.abs(frames(q)[1] - pose).max()))
            robot, rf = reversed_robot(q[6])
            theirs = ik_geo_solutions(robot, *ik_geo_input(pose, rf))
            counts[(len(ours), len(theirs))] = counts.get((len(ours), len(theirs)), 0) + 1
            if distinct(ours[:, :6], args.tolerance) == distinct(theirs, args.tolerance):
                count_same += 1
            else:
                count_differ += 1
            if flags.any():
                singular += 1
                continue
            if covered(ours[:, :6], theirs, args.tolerance) and covered(theirs, ours[:, :6], args.tolerance):
                same += 1
            else:
                differ += 1
                if len(ours) and len(theirs):
                    differing.append(
                        (
                            set_distance(ours[:, :6], theirs),
                            pose_error(pose, ours[:, :6], q[6]),
                            pose_error(pose, theirs, q[6]),
                        )
                    )
        print(
            f"answers: {args.n} poses (q7 random), this script's FK against the program's poses {fk_error:.1e}; "
            f"solution sets within {args.tolerance:g} rad: same {same}, differ {differ}, "
            f"a bezga branch flagged singular (not compared) {singular}; "
            f"distinct solution counts equal on {count_same}, unequal on {count_differ}"
        )
        for distance, ours_error, theirs_error in sorted(differing, reverse=True)[:10]:
            print(
                f"  differing pose: sets {distance:.2e} rad apart; pose error of bezga's {ours_error:.1e}, "
                f"of ik-geo's {theirs_error:.1e}"
            )
        print(
            "  (bezga branches, ik-geo exact solutions): poses "
            + ", ".join(f"{k}: {v}" for k, v in sorted(counts.items()))
        )

        timing_dump = Path(tmp) / "timing.txt"
        cpp_line = run(
            args.binary, "--n", args.timing_n, "--repeat", args.repeat, "--q7", args.q7, "--dump", timing_dump
        )
        timing = read_dump(timing_dump)
        robot, rf = reversed_robot(args.q7)
        inputs = [ik_geo_input(pose, rf) for _, pose, _, _ in timing]
        times = []
        for _ in range(args.repeat):
            start = time.process_time()
            for rotation, position in inputs:
                robot.get_ik(rotation, position)
            times.append((time.process_time() - start) / len(inputs))
        print(f"time per pose at q7 = {args.q7}, {args.timing_n} poses, median of {args.repeat} runs:")
        print(f"  bezga  {cpp_line}")
        print(f"  ik-geo get_ik, one Python call per pose: {statistics.median(times) * 1e6:.3f} us/pose")
    print("Panda URDF:")
    sub_arm_timing.report(arm, args.sub_arm_n, args.repeat)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
