#!/usr/bin/env python3
"""OMPL's constrained planner in C++ (bench/peers/ompl_constrained, against Debian's libompl) beside
bezga and the ladder graph on the orientation benchmark's (b) rows: the rotation about the tool axis
free over [-180, 180] deg, the tool on any path from A to B with its axis on the query's nominal axis.

    cmake -S . -B build/ompl-peer -G Ninja -DBEZGA_BUILD_TESTS=OFF -DBEZGA_BUILD_OMPL_PEER=ON
    cmake --build build/ompl-peer --target ompl_constrained
    nice taskset -c 1 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/ompl_peer.py --first 20
    ... ompl_peer.py --file bench/compare/queries-paper-limited-down.json --first 20
    ... ompl_peer.py --file bench/compare/queries-ur5e-down.json --first 20

Per query, in the same run:
- bezga: Planner(objective="executable") with free_axis_rotation=(-pi, pi), the orientation benchmark's
  settings (orientation_benchmark.bezga_case: judged by result.analyse and by forward kinematics);
- the ladder graph (orientation_benchmark.ladder_case, case (b); --no-ladder leaves it out);
- OMPL: one process per query (its RNG seeded with the query's seed), --ompl-time s for RRT-Connect.
  Its dense path (joint angles on the manifold) is judged here by the status' rules along the path as
  given: bezga.analyse_path on the tool poses forward kinematics gives at each state (orientations per
  sample: the joint-rate rule, the precision between samples, the clearance certified between them),
  the tool at least the safe distance from the boxes, the moving links' clearance (the program's, the
  statically pinned pieces left out as the status does) at least the safe distance, the wrist margin at
  least the scenario's default, the tool axis within 1e-9 rad of the nominal at every state (forward
  kinematics here, independent of the program's own figure) and the path's ends at A and B.

Writes bench/results/ompl-peer-<set>.csv (one row per query) and prints the tables.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import orientation
import orientation_benchmark as benchmark
from orientation import tool_axis_error
from queries import QUERY_FILE, load

import bezga

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
RESULTS = HERE.parent / "results"
PEER = ROOT / "build" / "ompl-peer" / "bench" / "peers" / "ompl_constrained"
AXIS_TOLERANCE = 1e-9  # rad, as bezga's answers are judged
END_TOLERANCE = 1e-9  # m: the path starts at A and ends at B
MIN_WRIST_MARGIN = 5e-4  # Scenario.min_wrist_margin's default


def query_text(query, header, args) -> str:
    """The program's input for one query (bench/peers/ompl_constrained.cpp's format)."""
    lines = [
        f"preset {header['preset']}",
        f"seed {query.seed}",
        f"time_limit {args.ompl_time!r}",
        f"margin {args.margin!r}",
        f"points {args.points}",
        f"safe_distance {header['safe_distance']!r}",
        "start " + " ".join(repr(float(v)) for v in query.start),
        "goal " + " ".join(repr(float(v)) for v in query.goal),
        "rpy " + " ".join(repr(float(v)) for v in query.rpy),
    ]
    for box in query.boxes:
        lines.append("box " + " ".join(repr(float(v)) for v in (*box.min, *box.max)))
    return "\n".join(lines) + "\n"


def run_peer(query, header, args) -> tuple[dict, np.ndarray]:
    """The program's key-value lines and its dense joint path ((0, 6) when not solved)."""
    done = subprocess.run(
        [str(args.peer)], input=query_text(query, header, args), capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        raise RuntimeError(f"{args.peer} failed on query {query.index}: {done.stderr.strip()}")
    values: dict = {}
    states = []
    for line in done.stdout.splitlines():
        key, _, rest = line.partition(" ")
        if key == "q":
            states.append([float(v) for v in rest.split()])
        else:
            values[key] = rest
    return values, np.array(states, dtype=float).reshape(-1, 6)


def branch_sequence(robot, q: np.ndarray) -> str:
    """The IK branches the joint path passes through, in order ("front-down-flip > front-up-flip"):
    at each state the branch whose solution at that state's own tool pose equals it (mod 2 pi)."""
    solutions = np.asarray(robot.ik(np.asarray(robot.fk(q)))[0])  # (n, 8, 6)
    gap = np.angle(np.exp(1j * (solutions - q[:, None, :])))
    nearest = np.argmin(np.where(np.isnan(gap), np.inf, np.abs(gap)).max(axis=2), axis=1)
    names = [bezga.BRANCHES[b] for k, b in enumerate(nearest) if k == 0 or b != nearest[k - 1]]
    return " > ".join(names)


def ompl_case(robot, query, header, args) -> dict:
    """OMPL on one query in case (b), judged by the status' rules along its dense path."""
    values, q = run_peer(query, header, args)
    row = {
        "ompl_solved": values.get("solved") == "1",
        "ompl_s": float(values["seconds"]),
        "ompl_solve_s": float(values.get("solve_seconds", "nan")),
        "ompl_reason": values.get("reason", ""),
        "ompl_start_states": int(values["start_states"]),
        "ompl_configurations": int(values.get("configurations", 0)),
        "ompl_configuration": values.get("configuration", ""),
        "ompl_goal_states": int(values["goal_states"]),
        "ompl_checks": int(values.get("checks", 0)),
        "ompl_sampler_draws": int(values.get("sampler_draws", 0)),
        "ompl_sampler_fallbacks": int(values.get("sampler_fallbacks", 0)),
        "ompl_success": False,
    }
    if not row["ompl_solved"]:
        return row
    T = np.asarray(robot.fk(q))
    points, rotations = T[:, :3, 3], T[:, :3, :3]
    report = bezga.analyse_path(
        robot, points, orientations=rotations, obstacles=query.boxes, safe_distance=header["safe_distance"]
    )
    axis = float(tool_axis_error(robot, q, bezga.rotation_from_rpy(query.rpy)[:, 2]).max())
    ends = max(np.linalg.norm(points[0] - query.start), np.linalg.norm(points[-1] - query.goal))
    clearance = float(values["clearance"])
    safe = header["safe_distance"]
    row.update(
        ompl_analysed=bool(report.executable),
        ompl_within_precision=bool(report.within_precision),
        ompl_largest_step=float(report.largest_step),
        ompl_max_joint_step=float(report.max_joint_step),
        ompl_between=report.between_clearance_failure,
        ompl_tool_clearance=float(report.tool_clearance),
        ompl_clearance=clearance,
        ompl_analysis_arm_clearance=float(report.arm_clearance),
        ompl_wrist_margin=float(report.wrist_margin),
        ompl_axis_error=axis,
        ompl_program_axis_error=float(values["axis_error"]),
        ompl_end_error=float(ends),
        ompl_invalid_states=int(values["invalid_states"]),
        ompl_joint_length=float(report.joint_length),
        ompl_path_length=float(report.cartesian_length),
        ompl_turn_deg=float(np.degrees(np.ptp(np.unwrap(q[:, 5])))),
        ompl_branches=branch_sequence(robot, q),
    )
    row["ompl_success"] = bool(
        report.executable
        and report.between_clearance_failure == "none"
        and report.self_collision_index < 0
        and report.tool_clearance >= safe
        and clearance >= safe
        and report.wrist_margin >= MIN_WRIST_MARGIN
        and axis <= AXIS_TOLERANCE
        and ends <= END_TOLERANCE
    )
    if not row["ompl_success"]:
        row["ompl_reason"] = report.summary()
    return row


def bezga_case(robot, query, header, args) -> dict:
    """bezga in case (b), judged as orientation_benchmark.bezga_case judges it (result.analyse, the tool
    axis by forward kinematics), with its path's joint and tool lengths."""
    scene = benchmark.query_scene(query, header, args.points, **orientation.freedom_keywords("b"))
    result, seconds = benchmark.timed_plan(robot, scene, benchmark.executable_ga(args, query.seed), args.order)
    row = {"b_status": result.status, "b_reason": result.reason, "b_s": seconds, "b_success": False}
    if result.status != "executable":
        return row
    report = result.analyse(robot)
    q = np.asarray(report.joint_angles)
    nominal = bezga.rotation_from_rpy(query.rpy)[:, 2]
    axis = float(tool_axis_error(robot, q, nominal).max()) if np.isfinite(q).all() else math.inf
    row.update(
        b_axis_error=axis,
        b_arm_clearance=float(report.arm_clearance),
        b_joint_length=float(report.joint_length),
        b_path_length=float(report.cartesian_length),
        b_success=bool(report.executable) and float(report.arm_clearance) > 0.0 and axis <= AXIS_TOLERANCE,
    )
    return row


def arguments(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--file", type=Path, default=QUERY_FILE)
    parser.add_argument("--csv", type=Path, default=None, help="default: bench/results/ompl-peer-<set>.csv")
    parser.add_argument("--first", type=int, default=20, help="the set's first this many queries")
    parser.add_argument("--only", type=int, nargs="+", default=None, help="just these query indices (no CSV)")
    parser.add_argument("--peer", type=Path, default=PEER, help="the ompl_constrained program")
    parser.add_argument("--ompl-time", type=float, default=5.0, help="RRT-Connect's time limit per query, s")
    parser.add_argument("--margin", type=float, default=0.3, help="m: the sampler's box around A and B")
    parser.add_argument("--no-ladder", action="store_true")
    parser.add_argument("--order", type=int, default=3)
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--population", type=int, default=100)
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--bounds", type=float, default=1.0)
    args = parser.parse_args(argv)
    if not args.peer.is_file():
        parser.error(f"--peer {args.peer} is not built (the cmake lines at the top of this script)")
    if not (args.ompl_time > 0 and args.margin >= 0 and args.first > 0):
        parser.error("--ompl-time must be > 0, --margin >= 0 and --first > 0")
    return args


def median(values, scale: float = 1.0, digits: int = 1) -> str:
    values = [v * scale for v in values if math.isfinite(v)]
    return f"{np.median(values):.{digits}f}" if values else "-"


def report(rows: list[dict], args, name: str) -> None:
    print(f"{name}: {len(rows)} queries, case (b); OMPL time limit {args.ompl_time:g} s; bezga {bezga.__version__}")
    columns = [("bezga", "b_success", "b_s", "b_joint_length", "b_path_length")]
    if not args.no_ladder:
        columns.append(
            ("ladder graph", "ladder_b_success", "ladder_b_s", "ladder_b_joint_length", "ladder_b_path_length")
        )
    columns.append(
        ("OMPL ProjectedStateSpace + RRT-Connect", "ompl_success", "ompl_s", "ompl_joint_length", "ompl_path_length")
    )
    print("\n| method | solved (verified) | median ms | median joint length, rad | median tool path, m |")
    print("|---|---:|---:|---:|---:|")
    for label, success, seconds, joints, tool in columns:
        good = [r for r in rows if r.get(success)]
        print(
            f"| {label} | {len(good)} | {median([r[seconds] for r in good], 1e3)} | "
            f"{median([r[joints] for r in good], digits=2)} | {median([r[tool] for r in good], digits=3)} |"
        )
    found = [r for r in rows if r["ompl_solved"]]
    print(f"\nOMPL found a path on {len(found)}; verified {sum(r['ompl_success'] for r in found)}")
    for r in found:
        if not r["ompl_success"]:
            print(f"  query {r['index']}: {r['ompl_reason']}")
    both = [r for r in rows if r["b_success"] and r["ompl_success"]]
    print(
        f"both bezga and OMPL: {len(both)}; bezga only: {sum(r['b_success'] and not r['ompl_success'] for r in rows)}; "
        f"OMPL only: {[r['index'] for r in rows if r['ompl_success'] and not r['b_success']]}"
    )
    statuses = {}
    for r in rows:
        if not r["ompl_success"]:
            statuses.setdefault(r["b_status"], []).append(r["index"])
    print(f"OMPL unsolved, by bezga's status: {statuses}")


def main(argv=None) -> int:
    args = arguments(argv)
    name = args.file.stem.removeprefix("queries-")
    header, queries = load(args.file)
    if args.only:
        queries = [q for q in queries if q.index in args.only]
    else:
        queries = queries[: args.first]
        if args.csv is None:
            args.csv = RESULTS / f"ompl-peer-{name}.csv"
    robot = bezga.Robot.preset(header["preset"])
    rows = []
    for query in queries:
        row: dict = {"index": query.index, "boxes": len(query.boxes)}
        row.update(bezga_case(robot, query, header, args))
        if not args.no_ladder:
            row.update(benchmark.ladder_case(robot, query, header, "b"))
        row.update(ompl_case(robot, query, header, args))
        rows.append(row)
        print(
            f"query {query.index:3d}: bezga {row['b_status']:<11} {row['b_success']!s:<5} "
            f"ladder {row.get('ladder_b_success', '-')!s:<5} ompl {row['ompl_solved']!s:<5} {row['ompl_success']!s:<5} "
            f"{row['ompl_s']:.2f} s",
            file=sys.stderr,
            flush=True,
        )
    if args.csv is not None:
        benchmark.write_csv(args.csv, rows)
    report(rows, args, name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
