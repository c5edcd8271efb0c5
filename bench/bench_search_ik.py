#!/usr/bin/env python3
"""The 1-D search IK (axes 2 and 3 parallel, axes 5 and 6 meeting) on the FANUC CRX-10iA: its solution
sets against an independent count and against ik-geo, then its time per pose beside ik-geo's, one run.

    taskset -c 0 env OMP_NUM_THREADS=1 .venv/bin/python bench/bench_search_ik.py --n 100000

--n joint vectors uniform in the CRX's limits (seed 29) and their poses (robot.fk). First the
answers: per pose, bezga's solutions (robot.ik_solutions: every one the search finds) against those
of bench/search_count_reference.py (a NumPy search over joint 4, not bezga's joint 1, on --samples
angles), the same set within --tolerance rad in every joint; each solution one side has and the
other lacks is counted by cause (a root the reference finds and bezga does not would be a bug of
bezga's search; what the reference misses it can explain: a fold or a close pair within one of its
samples). Then ik-geo (PyPI `ik-geo`) on --ikgeo-n poses: its solvers whose assumptions the CRX meets
(`two_parallel`: axes 2 and 3 parallel; `two_intersecting`: axes 5 and 6 meeting, described with
joints 5 and 6 at their common point; `gen_six_dof`: any 6R arm, on fewer poses as it is slow),
how many exact (not least-squares) solutions each returns, how many of those are on the pose and
among bezga's. Then the time per pose (CPU time of the one thread, median of --repeat runs):
robot.ik on --timed poses at once (the batch: the scalar search pose by pose), robot.ik and
robot.ik_solutions one pose per call (with the Python call), ik-geo's `two_parallel` one pose per
call, the reference, and for scale the spherical-wrist kernel's batch on the paper arm.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")  # per core: before the core's OpenMP starts
import numpy as np  # noqa: E402
import search_count_reference as reference  # noqa: E402  (bench/, beside this script)

import bezga  # noqa: E402

CRX_URDF = Path(__file__).resolve().parents[1] / "tests" / "data" / "urdf" / "crx10ia.urdf"
IK_GEO_SOLVERS = ("two_parallel", "two_intersecting", "gen_six_dof")
ON_POSE = 1e-6  # an ik-geo answer farther than this from the pose (any entry of the 4x4) is off it


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return statistics.median(times)


@dataclass
class Comparison:
    """Poses whose solution sets are the same; solutions only the reference has (a bug of bezga's
    search if any); bezga's solutions the reference lacks, by cause; poses whose own joint vector
    is among bezga's solutions; bezga's solution counts."""

    poses: int = 0
    same: int = 0
    reference_only: int = 0
    bezga_only: dict[str, int] = field(default_factory=dict)
    own_found: int = 0
    counts: dict[int, int] = field(default_factory=dict)


def compare_with_reference(robot, q, samples, tolerance, chunk=1000, progress=False) -> Comparison:
    """bezga's solution sets of the poses of the joint vectors q against the reference's; with
    `progress`, the running totals printed after each chunk of poses."""
    lines = reference.JointLines.of(robot)
    out = Comparison()
    for start in range(0, len(q), chunk):
        qc = q[start : start + chunk]
        T = robot.fk(qc)
        theirs = reference.solutions(robot, T, samples, lines)
        for i in range(len(qc)):
            ours = np.asarray(robot.ik_solutions(T[i])).reshape(-1, 6)
            out.poses += 1
            out.counts[len(ours)] = out.counts.get(len(ours), 0) + 1
            out.own_found += bool(reference.matched(qc[i][None], ours, 1e-7)[0])
            ours_matched = reference.matched(ours, theirs[i], tolerance)
            theirs_matched = reference.matched(theirs[i], ours, tolerance)
            out.reference_only += int((~theirs_matched).sum())
            for missed in ours[~ours_matched]:
                cause = reference.classify_missed(robot, T[i], missed, samples, lines)
                out.bezga_only[cause] = out.bezga_only.get(cause, 0) + 1
            out.same += bool(ours_matched.all() and theirs_matched.all() and len(ours) == len(theirs[i]))
        if progress:
            print(
                f"  after {out.poses} poses: same {out.same}, reference only {out.reference_only}, "
                f"bezga only {out.bezga_only}, own found {out.own_found}",
                flush=True,
            )
    out.counts = dict(sorted(out.counts.items()))
    return out


def ik_geo_robot(robot, solver="two_parallel"):
    """IK-Geo's description of the arm (joint axes h times the joints' signs, so that its angles are
    the user's; offsets p between points on consecutive axes at q = 0) for one of its solvers, and
    the tool orientation at q = 0: poses go in as (R R(0)^T)^T (ik-geo takes and returns the
    transpose of our rotation, bench_offset_wrist_ik.py). `two_intersecting` wants joints 5 and 6
    described at the point where their axes meet (its p56 = 0)."""
    import ik_geo

    frames = np.asarray(robot.frames(np.zeros(6)))
    end = np.asarray(robot.fk(np.zeros(6)))
    signs = np.asarray(robot.signs)
    h = [(signs[i] * frames[i, :3, 2]).tolist() for i in range(6)]
    points = [frames[i, :3, 3] for i in range(6)]
    if solver == "two_intersecting":
        points[4] = points[5] = reference.JointLines.of(robot).w0
    p = [points[0].tolist()] + [(points[i] - points[i - 1]).tolist() for i in range(1, 6)]
    p.append((end[:3, 3] - points[5]).tolist())
    return getattr(ik_geo.Robot, solver)(h, p), end[:3, :3]


def ik_geo_input(T, r6):
    return np.ascontiguousarray((T[:3, :3] @ r6.T).T), np.ascontiguousarray(T[:3, 3])


def ik_geo_answers(robot, geo, r6, T):
    """ik-geo's answers for one pose: (exact ones on the pose, exact ones off it, least-squares ones)."""
    exact, least_squares = [], 0
    for s, is_ls in geo.get_ik(*ik_geo_input(T, r6)):
        if is_ls:
            least_squares += 1
        else:
            exact.append(reference.wrapped(np.asarray(s)))
    exact = np.array(exact).reshape(-1, 6)
    on = np.abs(robot.fk(exact) - T).max(axis=(1, 2)) < ON_POSE if len(exact) else np.zeros(0, bool)
    return exact[on], int((~on).sum()), least_squares


def ik_geo_exact(robot, geo, r6, T):
    """ik-geo's exact solutions of one pose that are on it (user angles)."""
    return ik_geo_answers(robot, geo, r6, T)[0]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--samples", type=int, default=720, help="the reference's grid on joint 4")
    ap.add_argument("--tolerance", type=float, default=1e-9)
    ap.add_argument("--ikgeo-n", type=int, default=1000)
    ap.add_argument("--timed", type=int, default=500)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    print(
        f"SIMD variant {bezga._core.simd_variant()}, OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, "
        f"load {os.getloadavg()}"
    )
    robot = bezga.Robot.from_urdf(CRX_URDF)
    rng = np.random.default_rng(29)
    q = rng.uniform(robot.lower, robot.upper, size=(args.n, 6))
    t0 = time.time()
    c = compare_with_reference(robot, q, args.samples, args.tolerance, progress=True)
    print(
        f"\ncrx10ia: {c.poses} poses against the reference ({args.samples} samples of joint 4), {time.time() - t0:.0f} s"
    )
    print(f"  solution sets the same within {args.tolerance:g} rad: {c.same}, differ {c.poses - c.same}")
    print(f"  solutions only the reference finds (a bug of bezga's search): {c.reference_only}")
    print(f"  bezga's solutions the reference misses, by cause: {c.bezga_only}")
    print(f"  poses whose own joint vector is among bezga's: {c.own_found}")
    print(f"  solutions per pose (bezga): {c.counts}, in all {sum(k * v for k, v in c.counts.items())}")

    T = robot.fk(q[: args.ikgeo_n])
    geos = {}
    try:
        for solver in IK_GEO_SOLVERS:
            geos[solver] = ik_geo_robot(robot, solver)
    except ImportError:
        print("\nik-geo is not installed: its rows are left out")
    for solver, (geo, r6) in geos.items():
        m = len(T) if solver != "gen_six_dof" else min(len(T), 50)
        exact = off = ls = among = 0
        for i in range(m):
            on, off_i, ls_i = ik_geo_answers(robot, geo, r6, T[i])
            exact, off, ls = exact + len(on) + off_i, off + off_i, ls + ls_i
            among += int(reference.matched(on, np.asarray(robot.ik_solutions(T[i])).reshape(-1, 6), 1e-6).sum())
        print(
            f"  ik-geo {solver:17s} on {m} poses: exact {exact} (off the pose {off}, among bezga's {among}), least-squares {ls}"
        )

    m = min(args.n, args.timed)
    Tm = robot.fk(q[:m])
    batch = median_time(lambda: robot.ik(Tm), args.repeat) / m
    scalar = median_time(lambda: [robot.ik(Tm[i]) for i in range(m)], args.repeat) / m
    every = median_time(lambda: [robot.ik_solutions(Tm[i]) for i in range(m)], args.repeat) / m
    lines = reference.JointLines.of(robot)
    ref_time = median_time(lambda: reference.solutions(robot, Tm, args.samples, lines), 1) / m
    paper = bezga.Robot.preset("paper-limited")
    paper_poses = paper.fk(rng.uniform(np.maximum(paper.lower, -math.pi), np.minimum(paper.upper, math.pi), (20000, 6)))
    spherical = median_time(lambda: paper.ik(paper_poses), args.repeat) / len(paper_poses)
    print(f"\ntime per pose ({m} poses):")
    print(f"  bezga robot.ik batch        {batch * 1e6:9.1f} us (the scalar search pose by pose)")
    print(f"  bezga robot.ik one pose     {scalar * 1e6:9.1f} us (with the Python call)")
    print(f"  bezga ik_solutions one pose {every * 1e6:9.1f} us (with the Python call)")
    if "two_parallel" in geos:
        geo, r6 = geos["two_parallel"]
        inputs = [ik_geo_input(Tm[i], r6) for i in range(m)]
        ikgeo = median_time(lambda: [geo.get_ik(*x) for x in inputs], args.repeat) / m
        print(f"  ik-geo two_parallel get_ik  {ikgeo * 1e6:9.1f} us (with the Python call; no exact answer)")
    print(f"  the NumPy reference         {ref_time * 1e6:9.1f} us (vectorised over the poses)")
    print(f"  spherical kernel batch      {spherical * 1e6:9.3f} us (paper-limited)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
