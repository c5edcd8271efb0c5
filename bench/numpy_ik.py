#!/usr/bin/env python3
"""IK throughput baseline: the eight-branch validity of branch_validity() as a
vectorised NumPy closed form, the same math as cpp/src/kinematics/ik.cpp, timed on the same points as
bench/bench_ik.cpp (uniform in x, y in [-0.5, 0.5], z in [0, 1], R = I, paper-limited).

    taskset -c 0 python3 bench/numpy_ik.py --bench build/simd/bench/bench_ik

With --bench it also (1) has bench_ik dump its 100000 points with the C++ kernel's and
solve_ik's validity and checks this implementation against both, and (2) runs bench_ik in
the same process tree and prints the C++/NumPy ratios, all medians of repeated runs.
Without --bench it times NumPy alone (on its own copy of the points' distribution) and,
when `import bezga` works, checks against Robot.validity.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

PI = 3.14159265358979323846
TWO_PI = 2.0 * PI
LIMIT_TOLERANCE = 1e-12  # robot.hpp kLimitTolerance
SHOULDER_SINGULAR_RADIUS = 1e-9  # ik.cpp
WRIST_SINGULAR_SINE = 1e-10
REACH_TOLERANCE = 1e-10


def rot_x(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


class Robot:
    """The D-H table, limits and derived geometry of robot.cpp (derive_geometry)."""

    def __init__(self, alpha, a, d, offset, lower, upper):
        self.alpha, self.a, self.d, self.offset = map(np.asarray, (alpha, a, d, offset))
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        sign = lambda x: 1.0 if np.sin(x) > 0 else -1.0  # noqa: E731
        self.sigma1, self.sigma3, self.sigma4, self.sigma5 = (sign(self.alpha[j]) for j in (0, 2, 3, 4))
        self.d1, self.a1, self.a2 = self.d[0], self.a[0], self.a[1]
        self.lateral = self.d[1] + self.d[2]
        self.forearm = np.hypot(self.a[2], self.d[3])
        self.forearm_angle = np.arctan2(-self.sigma3 * self.d[3], self.a[2])
        self.tool_in_wrist = np.array([self.a[5], self.d[5] * np.sin(self.alpha[5]), self.d[5] * np.cos(self.alpha[5])])

    @classmethod
    def preset(cls, name):
        alpha = [PI / 2, 0, PI / 2, -PI / 2, PI / 2, 0]
        a = [0.100, 0.300, 0.11136, 0, 0, 0]
        d = [0.370, 0, 0, 0.300, 0, 0.105]
        if name == "paper":
            lo, hi = [-180] * 6, [180] * 6
        elif name == "paper-limited":
            lo, hi = [-170, -135, -170, -180, -125, -180], [170, 35, 155, 180, 125, 180]
        else:
            raise ValueError(f"unknown preset {name!r}")
        deg = lambda v: [x * PI / 180.0 for x in v]  # noqa: E731
        return cls(alpha, a, d, [0.0] * 6, deg(lo), deg(hi))

    def within(self, j, angle):
        """Robot::joint_within_limits on an array: the wrapped angle in range, or its smallest
        2*pi alternative at or above the lower limit not above the upper one."""
        lo, hi = self.lower[j] - LIMIT_TOLERANCE, self.upper[j] + LIMIT_TOLERANCE
        with np.errstate(invalid="ignore"):
            inside = (angle >= lo) & (angle <= hi)
            lifted = angle + TWO_PI * np.ceil((lo - angle) / TWO_PI)
            return inside | (lifted <= hi)


def wrap_angle(x):
    """wrap_angle of robot.cpp: IEEE remainder by 2*pi (ties to even), then (-pi, pi]."""
    y = x - TWO_PI * np.rint(x / TWO_PI)
    return np.where(y <= -PI, y + TWO_PI, y)


def branch_validity(robot: Robot, rotation, positions):
    """(n, 3) tool positions at one rotation -> (n, 8) bool, branch b = 4*shoulder + 2*elbow + wrist."""
    p = np.asarray(positions, float)
    n = p.shape[0]
    c = p - rotation @ robot.tool_in_wrist
    cx, cy, cz = c[:, 0], c[:, 1], c[:, 2]
    off = robot.offset
    valid = np.zeros((n, 8), dtype=bool)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = robot.sigma1 * robot.lateral
        rho2 = cx * cx + cy * cy
        in_cylinder = ~(rho2 < k * k - REACH_TOLERANCE)
        rho = np.sqrt(rho2)
        shoulder_singular = rho < SHOULDER_SINGULAR_RADIUS
        beta = np.arctan2(cy, cx)
        delta = np.arcsin(np.clip(k / rho, -1.0, 1.0))
        theta1 = (
            np.where(shoulder_singular, off[0], beta + delta),
            np.where(shoulder_singular, off[0] + PI, beta + PI - delta),
        )
        y = robot.sigma1 * (cz - robot.d1)
        # M = r03^T R Rx(alpha6)^T = Rx(a3)^T Rz(t23)^T Rx(a1)^T Rz(t1)^T R': expanded so that
        # only t1 and t23 vary per point.
        rp = rotation @ rot_x(robot.alpha[5]).T
        ca1, sa1, ca3, sa3 = (
            np.cos(robot.alpha[0]),
            np.sin(robot.alpha[0]),
            np.cos(robot.alpha[2]),
            np.sin(robot.alpha[2]),
        )
        s4, s5 = robot.sigma4, robot.sigma5
        # Wrist singular: rows 0, 1 of N0^T Rz(-theta4_ref), N0 = Rx(a4) Rz(t5) Rx(a5), t5 = 0 or pi.
        singular_rows = [
            (rot_x(robot.alpha[3]) @ rot_z(t5) @ rot_x(robot.alpha[4])).T @ rot_z(-off[3]) for t5 in (0.0, PI)
        ]

        for shoulder in range(2):
            t1 = theta1[shoulder]
            c1, s1 = np.cos(t1), np.sin(t1)
            x = c1 * cx + s1 * cy - robot.a1
            cos_gamma = (x * x + y * y - robot.a2**2 - robot.forearm**2) / (2 * robot.a2 * robot.forearm)
            reachable = in_cylinder & ~(np.abs(cos_gamma) > 1.0 + REACH_TOLERANCE)
            cg = np.clip(cos_gamma, -1.0, 1.0)
            sin_abs = np.sqrt(np.maximum(0.0, 1.0 - cg * cg))
            up_sign = -robot.sigma1 * (1.0 if shoulder == 0 else -1.0)
            # Columns of N = Rx(a1)^T Rz(t1)^T R', shape (3 rows, n) per column.
            row0 = c1[None, :] * rp[0][:, None] + s1[None, :] * rp[1][:, None]
            row1 = c1[None, :] * rp[1][:, None] - s1[None, :] * rp[0][:, None]
            n0, n1, n2 = row0, ca1 * row1 + sa1 * rp[2][:, None], ca1 * rp[2][:, None] - sa1 * row1
            ok1 = robot.within(0, wrap_angle(t1 - off[0]))
            for elbow in range(2):
                sg = (up_sign if elbow == 0 else -up_sign) * sin_abs
                t3 = np.arctan2(sg, cg) - robot.forearm_angle
                t2 = np.arctan2(y, x) - np.arctan2(robot.forearm * sg, robot.a2 + robot.forearm * cg)
                arm = (
                    reachable
                    & ok1
                    & robot.within(1, wrap_angle(t2 - off[1]))
                    & robot.within(2, wrap_angle(t3 - off[2]))
                )
                t23 = t2 + t3
                c23, s23 = np.cos(t23), np.sin(t23)
                p0 = c23 * n0 + s23 * n1  # rows of Rz(t23)^T N, each (3 columns, n)
                p1 = c23 * n1 - s23 * n0
                m0, m1, m2 = p0, ca3 * p1 + sa3 * n2, ca3 * n2 - sa3 * p1  # rows of M
                c5 = np.clip(-s4 * s5 * m2[2], -1.0, 1.0)
                sin5 = np.hypot(m0[2], m1[2])
                singular = sin5 < WRIST_SINGULAR_SINE
                t5s = np.where(c5 >= 0, 0.0, PI)
                rows = np.where((c5 >= 0)[None, None, :], singular_rows[0][:2, :, None], singular_rows[1][:2, :, None])
                col0 = np.stack([m0[0], m1[0], m2[0]])
                t6s = np.arctan2((rows[1] * col0).sum(0), (rows[0] * col0).sum(0))
                t5 = np.arctan2(sin5, c5)
                t4 = np.arctan2(s5 * m1[2], s5 * m0[2])
                t6 = np.arctan2(-s4 * m2[1], s4 * m2[0])
                wrist_angles = (
                    (np.where(singular, off[3], t4), np.where(singular, t5s, t5), np.where(singular, t6s, t6)),
                    (
                        np.where(singular, off[3], t4 + PI),
                        np.where(singular, t5s, -t5),
                        np.where(singular, t6s, t6 + PI),
                    ),
                )
                for wrist, (a4, a5, a6) in enumerate(wrist_angles):
                    ok = arm & robot.within(3, wrap_angle(a4 - off[3])) & robot.within(4, wrap_angle(a5 - off[4]))
                    valid[:, 4 * shoulder + 2 * elbow + wrist] = ok & robot.within(5, wrap_angle(a6 - off[5]))
    return valid


def box_points(n, seed=2024):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n), rng.uniform(0.0, 1.0, n)])


def median_rate(fn, n, repeats):
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return n / statistics.median(times)


def check_against_dump(robot, bench):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "ik_points.csv")
        subprocess.run([bench, f"--dump_points={path}"], check=True, stdout=subprocess.DEVNULL)
        with open(path) as f:
            header = f.readline().strip()
        data = np.loadtxt(path, delimiter=",", skiprows=2)
    points, kernel, reference = data[:, :3], data[:, 3:11].astype(bool), data[:, 11:19].astype(bool)
    ours = branch_validity(robot, np.eye(3), points)
    for name, other in (("solve_ik", reference), ("C++ kernel", kernel)):
        bad = int((ours != other).sum())
        print(f"check: NumPy vs {name}: {bad} of {ours.size} branch decisions differ ({header.lstrip('# ')})")
        if bad:
            sys.exit(f"NumPy closed form disagrees with {name}")
    return points


def check_against_bindings(robot_name, points, ours):
    try:
        import bezga
    except ImportError:
        print("check: `import bezga` failed; skipped the check against the bindings")
        return
    theirs = bezga.Robot.preset(robot_name).validity(points)
    bad = int((np.asarray(theirs, bool) != ours).sum())
    print(f"check: NumPy vs bezga.Robot.validity ({bezga.simd_variant()}): {bad} of {ours.size} differ")
    if bad:
        sys.exit("NumPy closed form disagrees with the bindings")


def cpp_rates(bench, repetitions):
    out = subprocess.run(
        [
            bench,
            "--benchmark_format=json",
            f"--benchmark_repetitions={repetitions}",
            "--benchmark_report_aggregates_only=true",
            "--benchmark_min_time=0.2",
        ],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    rates = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            rates[b["run_name"]] = b["poses/s"]
    return rates


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--bench", help="path to bench_ik: check against its dump and time it in the same run")
    parser.add_argument("--repeats", type=int, default=15, help="timed NumPy runs per size (median reported)")
    parser.add_argument("--cpp-repetitions", type=int, default=10, help="--benchmark_repetitions for bench_ik")
    args = parser.parse_args()

    robot_name = "paper-limited"
    robot = Robot.preset(robot_name)
    points = check_against_dump(robot, args.bench) if args.bench else box_points(100000)
    check_against_bindings(robot_name, points, branch_validity(robot, np.eye(3), points))

    numpy_rates = {}
    for n in (1000, 100000):
        sample = points[:n]
        repeats = args.repeats * (20 if n == 1000 else 1)
        numpy_rates[n] = median_rate(lambda: branch_validity(robot, np.eye(3), sample), n, repeats)
        print(
            f"NumPy {np.__version__} branch validity, n = {n}: {numpy_rates[n] / 1e6:.3f} M poses/s (median of {repeats})"
        )
    if not args.bench:
        return

    rates = cpp_rates(args.bench, args.cpp_repetitions)
    print("\n| n | variant | C++ poses/s | NumPy poses/s | C++ / NumPy |")
    print("|---:|---|---:|---:|---:|")
    for n in (1000, 100000):
        for name, rate in rates.items():
            if name.endswith(f"/{n}"):
                label = (
                    name.rsplit("/", 1)[0]
                    .replace("BM_BranchValidity/", "branch_validity ")
                    .replace("BM_SolveIkScalarLoop", "solve_ik loop")
                )
                print(
                    f"| {n} | {label} | {rate / 1e6:.2f} M | {numpy_rates[n] / 1e6:.3f} M | {rate / numpy_rates[n]:.1f}x |"
                )


if __name__ == "__main__":
    main()
