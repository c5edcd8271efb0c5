#!/usr/bin/env python3
"""General-pose IK and FK throughput, every implementation on the same poses, one run.

    OMP_NUM_THREADS=1 taskset -c 0 .venv/bin/python bench/bench_pose_ik.py --bench build/dev/bench/bench_ik

For the paper arm (preset paper-limited) and an ABB IRB 2400 (a D-H table built from its
published OPW parameters, the same as irb2400() in bench/bench_ik.cpp), 1 M joint vectors
uniform in the limits (clipped to +-pi) and their poses (robot.fk). Timed (CPU time of the one
thread, so a busy other core changes little), medians of --repeat runs: robot.ik and robot.fk from
Python on all of them, with fresh output arrays and with out= (the arrays of an earlier answer
written again: the Python layer's own cost); bench_ik's C++ batch kernel
(solve_ik_batch, fk_batch) and scalar loops (solve_ik, Robot::fk) on the same poses, read from
files this script writes; a vectorised NumPy closed form (numpy_pose_ik below: all eight
branches, angles and limits, theta6 from row 2 of M, no singular-case handling) on the first
200 k; ik-geo (PyPI `ik-geo`, IK-Geo's spherical-wrist, two-parallel solver, one Python call
per pose) on the first 20 k. Prints per-pose times and the ratios within this run, and checks
that NumPy and ik-geo solve the poses (FK of their solutions).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")  # per core: before the core's OpenMP starts
import numpy as np  # noqa: E402

import bezga  # noqa: E402

PI = math.pi


def irb2400() -> bezga.Robot:
    deg = PI / 180
    return bezga.Robot.from_dh(
        [-PI / 2, 0, -PI / 2, PI / 2, -PI / 2, 0],
        [0.100, 0.705, 0.135, 0, 0, 0],
        [0.615, 0, 0, 0.755, 0, 0.085],
        [x * deg for x in (-180, -100, -60, -200, -120, -400)],
        [x * deg for x in (180, 110, 65, 200, 120, 400)],
        offsets=[0, -PI / 2, 0, 0, 0, 0],
        name="irb2400",
    )


def robots():
    return {"paper-limited": bezga.Robot.preset("paper-limited"), "irb2400": irb2400()}


def joint_vectors(robot, n, seed=13):
    rng = np.random.default_rng(seed)
    lo = np.maximum(np.array(robot.lower), -3.14159)
    hi = np.minimum(np.array(robot.upper), 3.14159)
    return rng.uniform(lo, hi, size=(n, 6))


def median_time(fn, repeat):
    """Median CPU time of the process (user + system: page faults count) over ``repeat`` calls;
    with one thread it is the wall time of an idle core, and it stays so when the other core is busy."""
    times = []
    for _ in range(repeat):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return statistics.median(times)


# ---- the NumPy closed form (ik.cpp's, vectorised) ----


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    z, o = np.zeros_like(t), np.ones_like(t)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def numpy_pose_ik(robot, T):
    """q (N, 8, 6) (NaN out of reach) and valid (N, 8): solve_ik's regular case, vectorised."""
    al, a, d, off = map(np.asarray, (robot.alpha, robot.a, robot.d, robot.offset))
    lower, upper = np.asarray(robot.lower) - 1e-12, np.asarray(robot.upper) + 1e-12
    sgn = lambda x: 1.0 if math.sin(x) > 0 else -1.0  # noqa: E731
    s1, s3, s4, s5 = (sgn(al[j]) for j in (0, 2, 3, 4))
    lateral = d[1] + d[2]
    L3 = math.hypot(a[2], d[3])
    phi3 = math.atan2(-s3 * d[3], a[2])
    tool = np.array([a[5], d[5] * math.sin(al[5]), d[5] * math.cos(al[5])])
    R, p = T[:, :3, :3], T[:, :3, 3]
    c = p - R @ tool
    k = s1 * lateral
    with np.errstate(invalid="ignore", divide="ignore"):
        rho = np.hypot(c[:, 0], c[:, 1])
        beta = np.arctan2(c[:, 1], c[:, 0])
        delta = np.arcsin(np.clip(k / rho, -1, 1))
        Rt = R @ _rx(al[5]).T
        n = len(T)
        q = np.full((n, 8, 6), np.nan)
        valid = np.zeros((n, 8), bool)
        for shoulder, t1 in enumerate((beta + delta, beta + PI - delta)):
            c1, sn1 = np.cos(t1), np.sin(t1)
            x = c1 * c[:, 0] + sn1 * c[:, 1] - a[0]
            y = s1 * (c[:, 2] - d[0])
            cg = (x * x + y * y - a[1] ** 2 - L3**2) / (2 * a[1] * L3)
            reach = (np.abs(cg) <= 1 + 1e-10) & (rho * rho >= k * k - 1e-10)
            cg = np.clip(cg, -1, 1)
            sa = np.sqrt(1 - cg * cg)
            up = -s1 * (1 if shoulder == 0 else -1)
            r1 = _rz(t1) @ _rx(al[0])
            for elbow in range(2):
                sg = (up if elbow == 0 else -up) * sa
                t3 = np.arctan2(sg, cg) - phi3
                t2 = np.arctan2(y, x) - np.arctan2(L3 * sg, a[1] + L3 * cg)
                r03 = r1 @ _rz(t2 + t3) @ _rx(al[2])
                m = np.swapaxes(r03, 1, 2) @ Rt
                c5 = np.clip(-s4 * s5 * m[:, 2, 2], -1, 1)
                t5 = np.arctan2(np.hypot(m[:, 0, 2], m[:, 1, 2]), c5)
                t4 = np.arctan2(s5 * m[:, 1, 2], s5 * m[:, 0, 2])
                t6 = np.arctan2(-s4 * m[:, 2, 1], s4 * m[:, 2, 0])
                for wrist in range(2):
                    b = 4 * shoulder + 2 * elbow + wrist
                    th = np.stack([t1, t2, t3, t4 + wrist * PI, -t5 if wrist else t5, t6 + wrist * PI], -1) - off
                    qb = np.remainder(th + PI, 2 * PI) - PI  # [-pi, pi)
                    lifted = qb + 2 * PI * np.ceil((lower - qb) / (2 * PI))
                    ok = ((qb >= lower) & (qb <= upper)) | (lifted <= upper)
                    q[:, b] = np.where(reach[:, None], qb, np.nan)
                    valid[:, b] = reach & ok.all(-1)
    return q, valid


# ---- ik-geo ----


def ik_geo_robot(robot):
    """IK-Geo's description (joint axes h, offsets p at q = 0) of our D-H arm. Its tool frame
    is the base frame's orientation at q = 0, so poses go in as R R6(0)^T, and it takes (and its
    forward_kinematics returns) the transpose of our rotation matrix."""
    import ik_geo

    f = robot.frames(np.zeros(6))
    origins = f[:, :3, 3]
    h = [f[i, :3, 2].tolist() for i in range(6)]
    # Joint i turns about z of frame i-1 through its origin; joint 4's point is moved along its
    # axis to the wrist centre (frame 4's origin), where IK-Geo's spherical solver wants it.
    points = [origins[0], origins[1], origins[2], origins[4], origins[4], origins[5]]
    p = (
        [points[0].tolist()]
        + [(points[i] - points[i - 1]).tolist() for i in range(1, 6)]
        + [(origins[6] - points[5]).tolist()]
    )
    return ik_geo.Robot.spherical_two_parallel(h, p), f[6, :3, :3]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", help="path of bench_ik (C++ kernel and scalar loop on the same poses)")
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--numpy-n", type=int, default=200_000)
    ap.add_argument("--ikgeo-n", type=int, default=20_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(
        f"SIMD variant {bezga._core.simd_variant()}, OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, "
        f"load {os.getloadavg()}"
    )
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, robot in robots().items():
            q = joint_vectors(robot, args.n)
            T = robot.fk(q)
            q.tofile(os.path.join(tmp, f"{name}.q.f64"))
            T.tofile(os.path.join(tmp, f"{name}.poses.f64"))
            r = results[name] = {}
            r["robot.ik"] = median_time(lambda: robot.ik(T), args.repeat) / args.n
            lent = robot.ik_details(T)  # the arrays of one answer, lent to the next calls
            r["robot.ik out="] = median_time(lambda: robot.ik(T, out=lent), args.repeat) / args.n
            r["robot.ik_details"] = median_time(lambda: robot.ik_details(T), args.repeat) / args.n
            r["_core.ik"] = median_time(lambda: robot._core.ik(T, None), args.repeat) / args.n
            r["robot.fk"] = median_time(lambda: robot.fk(q), args.repeat) / args.n
            lent_poses = np.empty_like(T)
            r["robot.fk out="] = median_time(lambda: robot.fk(q, out=lent_poses), args.repeat) / args.n
            m = args.numpy_n
            r["numpy"] = median_time(lambda: numpy_pose_ik(robot, T[:m]), max(1, args.repeat // 2)) / m
            nq, nvalid = numpy_pose_ik(robot, T[:m])
            bq, bvalid = robot.ik(T[:m])
            r["numpy valid agreement"] = float((nvalid == bvalid).mean())
            back = robot.fk(nq[nvalid][:20000])
            target = np.repeat(T[:m, None], 8, 1)[nvalid][:20000]
            r["numpy max FK residual"] = float(np.abs(back - target).max())
            try:
                geo, r6 = ik_geo_robot(robot)
            except ImportError:
                geo = None
            if geo is not None:
                g = args.ikgeo_n
                rots = [np.ascontiguousarray((T[i, :3, :3] @ r6.T).T) for i in range(g)]
                pos = [np.ascontiguousarray(T[i, :3, 3]) for i in range(g)]

                def run_geo():
                    return [geo.get_ik(rots[i], pos[i]) for i in range(g)]

                r["ik-geo"] = median_time(run_geo, max(1, args.repeat // 2)) / g
                sols = run_geo()
                worst, count, exact = 0.0, 0, 0
                for i in range(0, g, 10):
                    exact += sum(1 for _, ls in sols[i] if not ls)
                    for qs, ls in sols[i]:
                        if ls:
                            continue
                        worst = max(worst, float(np.abs(robot.fk(np.asarray(qs)) - T[i]).max()))
                        count += 1
                r["ik-geo max FK residual"] = worst
                r["ik-geo exact solutions per pose"] = exact / len(range(0, g, 10))
        if args.bench:
            out = os.path.join(tmp, "bench.json")
            # Only the robots this script wrote poses for (bench_ik's kr6 robots make their own).
            subprocess.run(
                [
                    args.bench,
                    f"--poses_dir={tmp}",
                    "--benchmark_filter=(PoseIk|SolveIkPoseLoop|Fk).*/(paper-limited|irb2400)$",
                    f"--benchmark_repetitions={args.repeat}",
                    "--benchmark_report_aggregates_only=true",
                    f"--benchmark_out={out}",
                    "--benchmark_out_format=json",
                ],
                check=True,
                stdout=subprocess.DEVNULL,
            )
            with open(out) as results_file:
                benchmarks = json.load(results_file)["benchmarks"]
            for b in benchmarks:
                if b.get("aggregate_name") != "median":
                    continue
                parts = b["run_name"].split("/")
                robot_name = parts[-1]
                label = "/".join(parts[:-1]).removeprefix("BM_")
                unit = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9}[b["time_unit"]]
                results[robot_name]["C++ " + label] = b["cpu_time"] * unit / args.n
    for name, r in results.items():
        print(f"\n{name}: per pose (us) and poses/s")
        for key, value in r.items():
            if "agreement" in key or "residual" in key or "per pose" in key:
                print(f"  {key:36s} {value:.6g}")
            else:
                print(f"  {key:36s} {value * 1e6:9.4f} us  {1 / value / 1e6:8.3f} M/s")
        kernel = r.get("C++ PoseIk/avx512") or r.get("C++ PoseIk/avx2")
        if kernel:
            print(
                "  ratios: robot.ik out= / kernel {:.3f} (the Python layer), robot.ik / kernel {:.3f} (and fresh output"
                " arrays), scalar loop / kernel {:.2f}, numpy / kernel {:.1f}, ik-geo / kernel {:.0f}".format(
                    r["robot.ik out="] / kernel,
                    r["robot.ik"] / kernel,
                    r["C++ SolveIkPoseLoop"] / kernel,
                    r["numpy"] / kernel,
                    r.get("ik-geo", float("nan")) / kernel,
                )
            )
            fk = r.get("C++ Fk/avx512") or r.get("C++ Fk/avx2")
            print(
                "  FK: robot.fk out= / kernel {:.3f}, robot.fk / kernel {:.3f}, scalar loop / kernel {:.2f}".format(
                    r["robot.fk out="] / fk, r["robot.fk"] / fk, r["C++ FkScalarLoop"] / fk
                )
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
