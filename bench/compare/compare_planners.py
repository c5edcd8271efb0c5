#!/usr/bin/env python3
"""bezga against the tools users would pick instead, on the committed query set.

    pip install -e '.[bench]'                                                   # OMPL (2.x wheel)
    OMP_WAIT_POLICY=passive python3 bench/compare/compare_planners.py            # all 100 queries, ~6.5 min
    OMP_WAIT_POLICY=passive python3 bench/compare/compare_planners.py --queries 5

Per query and method: success = an executable path (one IK branch from A to B without a break,
`bezga.analyse_path(...).executable`) that is collision-free (whole-arm clearance > 0; the share with
clearance >= the safe distance is reported beside it), the planning time, and the path's quality.
Methods: the straight line; bezga (order 3 unless --order) with the seed's objective and with the
executable one, same GA settings and seed (population 100, 100 generations, bounds 1 m, else Table 3); OMPL RRT-Connect in joint space between the IK configurations of the shared
branch (queries.shared_branch), simplified, densified to --points states, mapped to tool points by FK
and judged by the same analysis at the fixed orientation. RRT-Connect does not hold the tool
orientation, so its "collision-free joint path" and "executable at the fixed orientation" are
reported apart, with the orientation error along its path.

Writes a markdown table to stdout and one CSV row per query (--csv); progress goes to stderr.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from pathlib import Path

import numpy as np
from queries import QUERY_FILE, arm_clearance, load, query_scene, shared_branch
from report import float_rows, markdown

import bezga
from bezga.roadmap import counterexample

HERE = Path(__file__).resolve().parent
DEFAULT_CSV = HERE.parent / "results" / "compare-planners-paper-limited.csv"


def largest_turn_deg(points: np.ndarray) -> float:
    """The largest change of direction (degrees) between neighbouring segments of a tool path."""
    d = np.diff(points, axis=0)
    d = d[np.linalg.norm(d, axis=1) > 1e-12]
    if len(d) < 2:
        return 0.0
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    return float(np.degrees(np.arccos(np.clip((u[1:] * u[:-1]).sum(axis=1), -1.0, 1.0))).max())


def judged(prefix: str, robot, points, query, header, seconds: float) -> dict:
    report = bezga.analyse_path(
        robot, points, rpy=query.rpy, obstacles=query.boxes, safe_distance=header["safe_distance"]
    )
    clearance = float(report.arm_clearance)
    row_break = {f"{prefix}_break": break_cause(robot, points, report, query.rpy)} if not report.executable else {}
    return {
        f"{prefix}_success": bool(report.executable) and clearance > 0.0,
        f"{prefix}_executable": bool(report.executable),
        f"{prefix}_coverage": float(report.coverage),
        f"{prefix}_arm_clearance": clearance,
        f"{prefix}_time_s": seconds,
        f"{prefix}_cartesian_length": float(report.cartesian_length),
        f"{prefix}_joint_length": float(report.joint_length),
        f"{prefix}_largest_turn_deg": largest_turn_deg(points),
    } | row_break


def break_cause(robot, points, report, rpy) -> str:
    """Why the best stretch ends short of A or B: "limits" when its branch (or its wrist partner,
    which a stretch may cross to) has no valid solution at the next point, "step" when a joint jumps."""
    if report.best_branch < 0:
        return "limits"
    first, last = report.stretch
    after = last + 1 if last < len(points) - 1 else first - 1
    valid = robot.validity(points[after][None], rpy)[0]
    return "step" if valid[report.best_branch] or valid[report.best_branch ^ 1] else "limits"


def ga_config(args, seed: int, objective: str) -> bezga.GAConfig:
    settings = dict(
        population=args.population,
        generations=args.generations,
        early_stop=args.early_stop,
        bounds=args.bounds,
        seed=seed,
        threads=args.threads,
    )
    return bezga.GAConfig(objective=objective, **settings)


def run_bezga(prefix, robot, query, header, args, objective) -> dict:
    began = time.perf_counter()
    result = bezga.Planner(
        robot, query_scene(query, header, args.plan_points), ga_config(args, query.seed, objective)
    ).plan(order=args.order)
    seconds = time.perf_counter() - began
    path = result.path
    if args.plan_points != args.points:  # judge the same curve at the same density as every other method
        path = bezga.Planner(robot, query_scene(query, header, args.points)).evaluate(result.control_points).path
    row = judged(prefix, robot, path, query, header, seconds)
    row[f"{prefix}_generations"] = result.generations_run
    row[f"{prefix}_objective"] = result.objective
    if objective == "executable":  # the roadmap's answer and where the time went
        row |= {
            f"{prefix}_status": result.status,
            f"{prefix}_code": result.verdict_code,
            f"{prefix}_roadmap_s": result.roadmap_time,
            f"{prefix}_ga_s": seconds - result.roadmap_time,
            f"{prefix}_segments": result.segments,
        }
    return row


def orientation_error_deg(robot, joints, rpy) -> float:
    """The largest angle (degrees) between the tool's orientation along a joint path and the fixed one."""
    rotations = robot.fk(joints)[:, :3, :3]
    target = bezga.rotation_from_rpy(rpy)
    cosine = (np.einsum("nij,ij->n", rotations, target) - 1.0) / 2.0  # trace(R^T R_target)
    return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))).max())


def run_rrt(robot, query, header, args, q_start, q_goal) -> dict:
    import rrt_connect  # OMPL only here: the other methods run without it

    found = rrt_connect.plan(robot, query.boxes, q_start, q_goal, seed=query.seed, time_limit_s=args.time_limit)
    row = {
        "rrt_found": found.solved,
        "rrt_time_s": found.plan_time_s,
        "rrt_checks": found.checks,
        "rrt_vertices": len(found.vertices),
    }
    if not found.solved:
        return row | {"rrt_collision_free": False, "rrt_success": False, "rrt_executable": False}
    joints = rrt_connect.densify(found.vertices, args.points)
    points = robot.fk(joints)[:, :3, 3]
    clearance = float(np.min(arm_clearance(robot, joints, query.boxes)))
    row |= {
        "rrt_collision_free": clearance > 0.0,
        "rrt_joint_clearance": clearance,
        "rrt_own_joint_length": float(np.linalg.norm(np.diff(joints, axis=0), axis=1).sum()),
        "rrt_orientation_error_deg": orientation_error_deg(robot, joints, query.rpy),
    }
    return row | judged("rrt", robot, points, query, header, found.plan_time_s)


def run_query(robot, query, header, args) -> dict:
    branch, q_start, q_goal, end_clearance = shared_branch(robot, query, query.rpy)
    row = {
        "index": query.index,
        "boxes": len(query.boxes),
        "seed": query.seed,
        "branch": branch,
        "end_clearance": end_clearance,
        "distance": float(np.linalg.norm(np.subtract(query.goal, query.start))),
    }
    began = time.perf_counter()
    line = bezga.straight_line(query.start, query.goal, args.points)
    row |= judged("line", robot, line, query, header, 0.0)
    row["line_time_s"] = time.perf_counter() - began  # building and checking the line is its "planning"
    row |= run_bezga("paper", robot, query, header, args, "paper")
    # The roadmap's grid for this robot and orientation, built once (cached across queries): its
    # build time apart, so that the executable objective's time per query is the obstacle pass,
    # the search and the GA.
    scene = bezga.Scenario(
        query.start,
        query.goal,
        rpy=query.rpy,
        points=args.plan_points,
        obstacles=query.boxes,
        safe_distance=header["safe_distance"],
    )
    answer = bezga.roadmap(robot, scene)
    row |= {"roadmap_build_s": 0.0 if answer.cached else answer.build_time, "roadmap_search_s": answer.search_time}
    row |= run_bezga("exec", robot, query, header, args, "executable")
    if not args.no_ompl:
        row |= run_rrt(robot, query, header, args, q_start, q_goal)
    if row.get("exec_status") == "infeasible":  # the claim must survive every other method and a GA without the roadmap
        by = [m for m in ("line", "paper", "rrt") if row.get(f"{m}_success") is True]
        found = counterexample(
            robot, scene, population=args.population // 2, generations=args.generations // 2, seed=query.seed
        )
        row["exec_refuted_by"] = "; ".join(by + ([f"GA without the roadmap: {found}"] if found else []))
    return row


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--queries", type=int, default=None, help="only the first K queries")
    parser.add_argument(
        "--only",
        type=lambda text: {int(i) for i in text.split(",")},
        default=None,
        help="only these query indices (comma-separated)",
    )
    parser.add_argument("--order", type=int, default=3, help="Bezier order of bezga's curves")
    parser.add_argument("--file", type=Path, default=QUERY_FILE)
    parser.add_argument("--csv", type=Path, default=DEFAULT_CSV, help="per-query results (written)")
    parser.add_argument("--points", type=int, default=1000, help="points per path (and RRT-Connect states)")
    parser.add_argument(
        "--plan-points",
        type=int,
        default=None,
        help="points the GA's objectives sample (default --points; fewer is faster); the curve is judged at --points",
    )
    parser.add_argument("--population", type=int, default=100)
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument(
        "--bounds",
        type=float,
        default=1.0,
        help="GA: control points within [-b, b]^3 m; the seed's 0.5517 stops below the queries' z up to 1 m",
    )
    parser.add_argument(
        "--early-stop", type=int, default=0, help="GA: stop after this many generations without improvement"
    )
    parser.add_argument("--threads", type=int, default=0, help="GA threads (0: OpenMP's default)")
    parser.add_argument("--time-limit", type=float, default=1.0, help="RRT-Connect: seconds per query")
    parser.add_argument("--no-ompl", action="store_true", help="skip RRT-Connect")
    args = parser.parse_args(argv)
    args.plan_points = args.plan_points or args.points
    header, queries = load(args.file)
    queries = [q for q in queries[: args.queries] if args.only is None or q.index in args.only]
    robot = bezga.Robot.preset(header["preset"])
    rows = []
    began = time.perf_counter()
    for query in queries:
        rows.append(run_query(robot, query, header, args))
        r = rows[-1]
        print(
            f"query {query.index:3d}: line {r['line_success']:d} paper {r['paper_success']:d} exec {r['exec_success']:d}"
            + ("" if args.no_ompl else f" rrt {r['rrt_collision_free']:d}/{r['rrt_success']:d}")
            + f"  ({time.perf_counter() - began:.0f} s)",
            file=sys.stderr,
            flush=True,
        )
    args.csv.parent.mkdir(parents=True, exist_ok=True)
    keys = list(dict.fromkeys(key for r in rows for key in r))
    with args.csv.open("w", newline="") as f:
        writer = csv.DictWriter(f, keys, restval="")
        writer.writeheader()
        writer.writerows(rows)
    print(
        f"GA: order {args.order}, population {args.population}, generations {args.generations}, early stop "
        f"{args.early_stop or 'off'}, bounds {args.bounds:g} m, {args.plan_points} points (judged at {args.points}); "
        f"RRT-Connect: {args.time_limit:g} s limit; bezga {bezga.__version__}\n"
    )
    print(markdown(float_rows(rows), header["safe_distance"]))
    print(f"\n{len(rows)} queries in {time.perf_counter() - began:.0f} s; per-query results: {args.csv}")
    sys.stdout.flush()
    sys.stderr.flush()
    # nanobind reports OMPL objects kept alive by C++-side references as leaks at interpreter exit; skip that noise.
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
