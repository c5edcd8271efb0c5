#!/usr/bin/env python3
"""The orientation benchmark: bezga with the tool orientation fixed, with the rotation about the tool
axis free, and with a tilt tolerance besides, beside a ladder graph and OMPL's constrained planning.

    nice taskset -c 1 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/orientation_benchmark.py
    ... orientation_benchmark.py --file bench/compare/queries-paper-limited-down.json
    ... orientation_benchmark.py --only 0 16 29 --no-ompl            # a few queries while developing
    ... orientation_benchmark.py --cases b --no-ompl --no-ladder --csv b.csv  # (b) alone, no tables

Cases per query (orientation.freedom_keywords): (a) the query's fixed orientation; (b) the rotation
about the tool axis free over [-180, 180] deg (Scenario free_axis_rotation); (c) (b) plus a 5 deg tilt
tolerance (tilt_tolerance). bezga runs Planner(objective="executable") (order 3, population 100,
100 generations, bounds 1 m, the query's seed, one thread). Every executable answer of bezga is judged again: (a) by bezga.analyse_path at the query's
orientation; (b), (c) by result.analyse(robot) (the analysis under the scenario it was planned for);
and always by forward kinematics of the analysed joint angles: the tool axis' largest angle from the
nominal one (within 1e-9 rad, or the tilt tolerance in (c)) and the tool point's distance from the path.
Success = executable, whole-arm clearance > 0 and the axis check passed.

Peers, on the same queries: the ladder graph (ladder_graph.py: on the straight line, then, when that
fails, on today's roadmap's polyline at the fixed orientation) and OMPL's constrained RRT-Connect
(ompl_constrained.py, --ompl-time s per query) in (a) and (b). Neither samples a tilt: a (b) answer
holds the axis exactly and so is also an answer to (c), so (c)'s peer columns are (b)'s.

Writes bench/results/orientation-benchmark-<set>.csv, one row per query, and prints the tables.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import math
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import orientation
from ladder_graph import plan as ladder_plan
from ladder_graph import verify as ladder_verify
from orientation import freedom_keywords, rotated_rpy, tool_axis_error, tool_position_error
from queries import QUERY_FILE, executable_ga, load, query_scene, shared_branch, timed_plan

import bezga

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent / "results"
CASES = ("a", "b", "c")
AXIS_TOLERANCE = 1e-9  # rad: the tool axis held "exactly"
TILT = math.radians(5.0)
LINE_TOLERANCE = 1e-3  # m: the analysis' own position precision
CHECK_POINTS = 1000


def axis_allowance(case: str) -> float:
    return AXIS_TOLERANCE + (TILT if case == "c" else 0.0)


def path_digest(path) -> str:
    """The SHA-256 of a path's float64 bytes: equal only when every bit of every point is."""
    return hashlib.sha256(np.ascontiguousarray(path, dtype=np.float64).tobytes()).hexdigest()


def write_csv(path: Path, rows: list[dict]) -> None:
    """The rows as CSV at path, one column per key any row has (in the order they first appear)."""
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, keys)
        writer.writeheader()
        writer.writerows(rows)


def bezga_case(robot, query, header, case: str, args) -> dict:
    """bezga on one query in one case, judged twice."""
    row = {f"{case}_reason": "", f"{case}_success": False}
    scene = query_scene(query, header, args.points, **freedom_keywords(case))
    result, row[f"{case}_s"] = timed_plan(robot, scene, executable_ga(args, query.seed), args.order)
    row[f"{case}_status"], row[f"{case}_reason"] = result.status, result.reason
    row[f"{case}_verdict_code"] = result.verdict_code
    row[f"{case}_path_sha256"] = path_digest(result.path)
    if result.status != "executable":
        return row
    if case == "a":
        report = bezga.analyse_path(
            robot, result.path, rpy=query.rpy, obstacles=query.boxes, safe_distance=header["safe_distance"]
        )
    else:
        report = result.analyse(robot)
    q = np.asarray(report.joint_angles)
    finite = np.isfinite(q).all()
    nominal = bezga.rotation_from_rpy(query.rpy)[:, 2]
    axis = float(tool_axis_error(robot, q, nominal).max()) if finite else math.inf
    line = float(tool_position_error(robot, q, result.path).max()) if finite else math.inf
    row[f"{case}_analysed"] = bool(report.executable)
    row[f"{case}_arm_clearance"] = float(report.arm_clearance)
    row[f"{case}_axis_error"] = axis
    row[f"{case}_position_error"] = line
    row[f"{case}_success"] = (
        bool(report.executable) and float(report.arm_clearance) > 0.0 and axis <= axis_allowance(case)
    )
    return row


def roadmap_polyline(robot, query, header) -> np.ndarray | None:
    """Today's roadmap's polyline at the query's fixed orientation, None when it has none."""
    scene = bezga.Scenario(
        query.start, query.goal, rpy=query.rpy, obstacles=query.boxes, safe_distance=header["safe_distance"]
    )
    try:
        answer = bezga.roadmap(robot, scene)
    except ValueError:  # A or B outside every branch
        return None
    return answer.path if answer.solvable and len(answer.path) >= 2 else None


def ladder_case(robot, query, header, case: str) -> dict:
    """The ladder graph on the straight line, then (when that fails) on the roadmap's polyline."""
    free = None if case == "a" else (-math.pi, math.pi)
    answer = ladder_plan(
        robot, query.start, query.goal, query.rpy, query.boxes, header["safe_distance"], free_axis_rotation=free
    )
    along = "line"
    if not answer.solved:
        polyline = roadmap_polyline(robot, query, header)
        if polyline is not None:
            on_polyline = ladder_plan(
                robot,
                query.start,
                query.goal,
                query.rpy,
                query.boxes,
                header["safe_distance"],
                free_axis_rotation=free,
                polyline=polyline,
            )
            on_polyline.seconds += answer.seconds
            answer, along = on_polyline, "roadmap polyline"
    row = {
        f"ladder_{case}_along": along,
        f"ladder_{case}_solved": answer.solved,
        f"ladder_{case}_s": answer.seconds,
        f"ladder_{case}_rungs": answer.rungs,
        f"ladder_{case}_reason": answer.reason,
        f"ladder_{case}_success": False,
    }
    if answer.solved:
        verdict = ladder_verify(robot, answer, query.rpy, query.boxes, header["safe_distance"])
        row[f"ladder_{case}_analysed"] = verdict.executable
        row[f"ladder_{case}_pieces"] = verdict.pieces
        row[f"ladder_{case}_axis_error"] = verdict.axis_error
        row[f"ladder_{case}_joint_length"] = answer.joint_length
        row[f"ladder_{case}_path_length"] = answer.path_length
        row[f"ladder_{case}_angle_range_deg"] = float(np.degrees(np.ptp(np.unwrap(answer.angles))))
        row[f"ladder_{case}_success"] = (
            verdict.executable and verdict.arm_clearance > 0.0 and verdict.axis_error <= AXIS_TOLERANCE
        )
        if not verdict.executable:
            row[f"ladder_{case}_reason"] = verdict.summary
    return row


def end_configurations_free(robot, query, header) -> tuple[np.ndarray, np.ndarray]:
    """Start and goal configurations for the rotation-free case: over 36 rotations at each end, the
    branch valid at both (at any rotations) whose arm is farthest from the boxes at its worse end."""
    best, ends = -math.inf, (np.full(6, np.nan), np.full(6, np.nan))
    rotations = orientation.fixed_rotations(36)

    def solutions(point):
        poses = np.tile(np.eye(4), (len(rotations), 1, 1))
        for k, psi in enumerate(rotations):
            poses[k, :3, :3] = bezga.rotation_from_rpy(rotated_rpy(query.rpy, psi))
        poses[:, :3, 3] = point
        q, valid = robot.ik(poses)[:2]
        return np.asarray(q), np.asarray(valid)

    qa, va = solutions(query.start)
    qb, vb = solutions(query.goal)
    boxes = list(query.boxes)
    for branch in range(8):
        ka, kb = np.flatnonzero(va[:, branch]), np.flatnonzero(vb[:, branch])
        if not len(ka) or not len(kb):
            continue
        ca = np.asarray(robot.arm_clearance(qa[ka, branch], boxes)) if boxes else np.full(len(ka), np.inf)
        cb = np.asarray(robot.arm_clearance(qb[kb, branch], boxes)) if boxes else np.full(len(kb), np.inf)
        i, j = int(np.argmax(ca)), int(np.argmax(cb))
        if min(ca[i], cb[j]) > best:
            best, ends = min(ca[i], cb[j]), (qa[ka[i], branch], qb[kb[j], branch])
    return ends


def ompl_case(robot, query, header, case: str, args) -> dict:
    import ompl_constrained

    if case == "a":
        branch, q_start, q_goal, _ = shared_branch(robot, query, query.rpy)
        ready = branch >= 0
    else:
        q_start, q_goal = end_configurations_free(robot, query, header)
        ready = bool(np.isfinite(q_start).all() and np.isfinite(q_goal).all())
    row = {f"ompl_{case}_solved": False, f"ompl_{case}_s": 0.0, f"ompl_{case}_success": False}
    if not ready:
        row[f"ompl_{case}_reason"] = "no IK branch valid at both ends"
        return row
    answer = ompl_constrained.plan(
        robot,
        query.start,
        query.goal,
        query.rpy,
        q_start,
        q_goal,
        query.boxes,
        header["safe_distance"],
        rotation_free=case != "a",
        seed=query.seed,
        time_limit_s=args.ompl_time,
    )
    row[f"ompl_{case}_solved"], row[f"ompl_{case}_s"] = answer.solved, answer.plan_time_s
    if not answer.solved:
        row[f"ompl_{case}_reason"] = f"no path within {args.ompl_time:g} s"
        return row
    dense = densify(answer.vertices, CHECK_POINTS)
    T = np.asarray(robot.fk(dense))
    points = T[:, :3, 3]
    nominal = bezga.rotation_from_rpy(query.rpy)
    axis = float(tool_axis_error(robot, dense, nominal[:, 2]).max())
    line = np.asarray(query.goal) - np.asarray(query.start)
    off = points - np.asarray(query.start)
    across = off - np.outer(off @ line / (line @ line), line)
    step = float(np.abs(np.diff(dense, axis=0)).max())
    clearance = float(np.asarray(robot.arm_clearance(dense, list(query.boxes))).min()) if query.boxes else math.inf
    row[f"ompl_{case}_axis_error"] = axis
    row[f"ompl_{case}_line_error"] = float(np.linalg.norm(across, axis=1).max())
    row[f"ompl_{case}_largest_step"] = step
    row[f"ompl_{case}_joint_length"] = ompl_constrained.joint_length(answer.vertices)
    row[f"ompl_{case}_path_length"] = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    if case == "a":
        report = bezga.analyse_path(
            robot, points, rpy=query.rpy, obstacles=query.boxes, safe_distance=header["safe_distance"]
        )
        analysed = bool(report.executable) and float(report.arm_clearance) > 0.0
    else:  # the analysis takes no orientation profile: the same rules, checked here on the joint path
        analysed = step <= bezga.default_max_joint_step(CHECK_POINTS) and clearance > 0.0
    row[f"ompl_{case}_analysed"] = analysed
    row[f"ompl_{case}_success"] = (
        analysed and row[f"ompl_{case}_line_error"] <= LINE_TOLERANCE and axis <= ompl_constrained.AXIS_ACCEPTED
    )
    return row


def densify(vertices: np.ndarray, count: int) -> np.ndarray:
    """count states equally spaced by joint-space arc length along the polyline."""
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(vertices, axis=0), axis=1))))
    t = np.linspace(0.0, s[-1], count)
    return np.column_stack([np.interp(t, s, vertices[:, j]) for j in range(6)])


def run(robot, query, header, args) -> dict:
    row: dict = {"index": query.index, "boxes": len(query.boxes)}
    for case in args.cases:
        row.update(bezga_case(robot, query, header, case, args))
    if not args.no_ladder:
        for case in ("a", "b"):
            row.update(ladder_case(robot, query, header, case))
    if not args.no_ompl:
        for case in ("a", "b"):
            row.update(ompl_case(robot, query, header, case, args))
    return row


def arguments(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--file", type=Path, default=QUERY_FILE)
    parser.add_argument("--csv", type=Path, default=None, help="default: bench/results/orientation-benchmark-<set>.csv")
    parser.add_argument("--tool", choices=("identity", "turned-x90"), default="identity")
    parser.add_argument("--order", type=int, default=3)
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--population", type=int, default=100)
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--bounds", type=float, default=1.0)
    parser.add_argument("--ompl-time", type=float, default=2.0, help="OMPL's time limit per query and case, s")
    parser.add_argument("--no-ompl", action="store_true")
    parser.add_argument("--no-ladder", action="store_true")
    parser.add_argument(
        "--cases", nargs="+", choices=CASES, default=list(CASES), help="bezga's cases (tables need all)"
    )
    parser.add_argument("--only", type=int, nargs="+", default=None, help="just these query indices (no CSV)")
    return parser.parse_args(argv)


def median_ms(values) -> str:
    values = [v * 1e3 for v in values if math.isfinite(v)]
    return f"{np.median(values):.1f}" if values else "-"


def report(rows: list[dict], args, name: str) -> None:
    print(f"{name}, tool {args.tool}: {len(rows)} queries; bezga order {args.order}, one thread; {bezga.__version__}")
    print("\n| case | executable | infeasible | not-found | verified | median ms (executable) |")
    print("|---|---:|---:|---:|---:|---:|")
    for case in CASES:
        counts = Counter(r[f"{case}_status"] for r in rows)
        ok = [r for r in rows if r[f"{case}_status"] == "executable"]
        print(
            f"| ({case}) | {counts['executable']} | {counts['infeasible']} | {counts['not-found']} | "
            f"{sum(r[f'{case}_success'] for r in ok)} | {median_ms(r[f'{case}_s'] for r in ok)} |"
        )
    for case in CASES:
        reasons = Counter(
            " ".join(r[f"{case}_reason"].split()[:4])
            for r in rows
            if r[f"{case}_status"] in ("infeasible", "not-found")
        )
        if reasons:
            print(f"\n({case}) reasons: " + "; ".join(f"{k} x{n}" for k, n in reasons.most_common()))
    unsolved = [r for r in rows if r["a_status"] != "executable"]
    print(f"\n(a)'s {len(unsolved)} queries without an executable answer, solved (verified) by each method:")
    print("| method | (a) fixed | (b) rotation free | median ms (b, solved) |\n|---|---:|---:|---:|")
    columns = [("bezga", "{c}_success", "{c}_s")]
    if not args.no_ladder:
        columns.append(("ladder graph", "ladder_{c}_success", "ladder_{c}_s"))
    if not args.no_ompl:
        columns.append(("OMPL constrained RRT-Connect", "ompl_{c}_success", "ompl_{c}_s"))
    for label, success, seconds in columns:
        a = sum(bool(r.get(success.format(c="a"))) for r in unsolved)
        b_rows = [r for r in unsolved if r.get(success.format(c="b"))]
        print(f"| {label} | {a} | {len(b_rows)} | {median_ms(r[seconds.format(c='b')] for r in b_rows)} |")
    print("\nall queries, solved (verified) and median time of the solved ones:")
    print(
        "| method | (a) | (a) median ms | (b) | (b) median ms | (b) median joint length, rad |\n|---|---:|---:|---:|---:|---:|"
    )
    for label, success, seconds in columns:
        cells = []
        for c in ("a", "b"):
            good = [r for r in rows if r.get(success.format(c=c))]
            cells += [str(len(good)), median_ms(r[seconds.format(c=c)] for r in good)]
        prefix = success.split("{c}")[0]
        lengths = [
            r[f"{prefix}b_joint_length"]
            for r in rows
            if r.get(success.format(c="b")) and f"{prefix}b_joint_length" in r
        ]
        cells.append(f"{np.median(lengths):.2f}" if lengths else "-")
        print(f"| {label} | " + " | ".join(cells) + " |")
    lost = [r["index"] for r in rows if r["a_success"] and r["b_status"] != "executable"]
    print(f"\nexecutable in (a) but not in (b): {lost or 'none'}")


def main(argv=None) -> int:
    args = arguments(argv)
    name = args.file.stem.removeprefix("queries-")
    if args.csv is None and args.only is None:
        suffix = "" if args.tool == "identity" else f"-{args.tool}"
        args.csv = RESULTS / f"orientation-benchmark-{name}{suffix}.csv"
    header, queries = load(args.file)
    if args.only:
        queries = [q for q in queries if q.index in args.only]
    robot = orientation.tools(bezga.Robot.preset(header["preset"]))[args.tool]
    rows = []
    for q in queries:
        rows.append(run(robot, q, header, args))
        r = rows[-1]
        print(
            f"query {q.index:3d}: a {r.get('a_status', '-'):<11} b {r.get('b_status', '-'):<11} "
            f"ladder {r.get('ladder_a_success', '-')!s:<5} {r.get('ladder_b_success', '-')!s:<5} "
            f"ompl {r.get('ompl_a_success', '-')!s:<5} {r.get('ompl_b_success', '-')!s:<5}",
            file=sys.stderr,
            flush=True,
        )
    if args.csv is not None:
        write_csv(args.csv, rows)
    if list(args.cases) == list(CASES):
        report(rows, args, name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
