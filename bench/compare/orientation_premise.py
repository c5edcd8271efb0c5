#!/usr/bin/env python3
"""Does a fixed rotation about the tool axis make a query executable that is not at its own?

    nice taskset -c 1 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/orientation_premise.py
    ... orientation_premise.py --file bench/compare/queries-paper-limited-down.json
    ... orientation_premise.py --only 0 16 29 --tool identity        # a few queries while developing

Per query and tool (the preset's identity tool, and the tool turned 90 deg about x,
orientation.turned_tool): today's Planner(objective="executable") (which asks the roadmap first) at
the query's fixed orientation; for each query that is not executable there, the same planner at the
35 other rotations R(rpy) Rz(psi), psi = 10, 20, ..., 350 deg, in that order, stopping at the first
executable one: first the roadmap's verdict at that rotation (bezga.roadmap; an infeasible verdict is
its proof and ends that rotation), then, where it proves nothing, the planner, at most --planner-runs
times per query (the GA is the expensive part: 5 s and more where it finds nothing). An executable
answer counts only when bezga.analyse_path agrees at that rotation (executable, whole-arm
clearance > 0).

With the identity tool the tool axis is joint 6's and the TCP lies on it, so R Rz(psi) leaves theta1..theta5
as they are and moves theta6 by psi (checked on every query's start by check_wrist_fact): only joint 6's
limits can change the answer. With the turned tool theta4..theta6 change with psi.

Writes bench/results/orientation-premise-<set>[-<tool>].csv (one row per tool and query; the tool in
the name when one is asked for) and prints the tallies.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from orientation import fixed_rotations, rotated_rpy, tools
from queries import QUERY_FILE, executable_ga, load, timed_plan

import bezga

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent / "results"


def plan_at(robot, query, header, rpy, args) -> tuple[str, str, float, bool]:
    """(status, reason, seconds, verified) of the executable planner at one fixed orientation."""
    scene = bezga.Scenario(
        query.start,
        query.goal,
        rpy=rpy,
        points=args.points,
        obstacles=query.boxes,
        safe_distance=header["safe_distance"],
    )
    began = time.perf_counter()
    try:
        result, seconds = timed_plan(robot, scene, executable_ga(args, query.seed), args.order)
    except ValueError as refused:  # A or B out of reach or outside every branch's limits at this rotation
        return "refused", str(refused), time.perf_counter() - began, False
    verified = False
    if result.status == "executable":
        report = bezga.analyse_path(
            robot, result.path, rpy=rpy, obstacles=query.boxes, safe_distance=header["safe_distance"]
        )
        verified = bool(report.executable) and float(report.arm_clearance) > 0.0
    return result.status, result.reason, seconds, verified


def roadmap_infeasible(robot, query, header, rpy) -> str | None:
    """The roadmap's proof at one rotation as a tally label ("infeasible: <code>", or "refused" when A
    or B is outside every branch), None when it proves nothing (the planner is then asked)."""
    scene = bezga.Scenario(
        query.start, query.goal, rpy=rpy, obstacles=query.boxes, safe_distance=header["safe_distance"]
    )
    try:
        answer = bezga.roadmap(robot, scene)
    except ValueError:
        return "refused: A or B outside every branch"
    if answer.code in ("solvable", "unresolved"):
        return None
    return f"infeasible: {answer.code}"


def verdict(status: str, reason: str) -> str:
    """A short label for a tally: the status, and for infeasible the reason's first words."""
    if status == "refused":
        return "refused: A or B outside every branch"
    if status != "infeasible":
        return status
    return "infeasible: " + " ".join(reason.split()[:5])


def check_wrist_fact(robot, query, psi: float) -> float:
    """Largest change of theta1..theta5 (rad, over the valid branches) at the query's start between its
    rotation and the one turned by psi; 0 up to rounding when the tool axis is joint 6's."""
    q0, v0 = robot.ik(_pose(query.start, query.rpy))
    q1, v1 = robot.ik(_pose(query.start, rotated_rpy(query.rpy, psi)))
    both = np.asarray(v0) & np.asarray(v1)
    if not both.any():
        return 0.0
    d = np.asarray(q1)[both, :5] - np.asarray(q0)[both, :5]
    return float(np.abs(np.mod(d + math.pi, 2 * math.pi) - math.pi).max())


def _pose(point, rpy) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = bezga.rotation_from_rpy(rpy)
    T[:3, 3] = point
    return T


def fixed_row(robot, tool: str, query, header, args, known: dict | None = None) -> dict:
    """One query at its own rotation (planned, or ``known``: its row of a roadmap_answers.py CSV made
    with the same planner settings); the rotations' columns are filled by rotate."""
    if known is None:
        status, reason, seconds, verified = plan_at(robot, query, header, query.rpy, args)
    else:
        status, reason = known["status"], known["reason"]
        seconds, verified = float(known["plan_s"]), known["success"] == "True"
    return {
        "tool": tool,
        "index": query.index,
        "fixed_status": status,
        "fixed_verified": verified,
        "fixed_reason": reason,
        "fixed_s": seconds,
        "solved_at_deg": "",
        "rotations_tried": 0,
        "planner_runs": 0,
        "rotated_verdicts": "",
        "rotated_s": 0.0,
        "wrist_fact_rad": check_wrist_fact(robot, query, math.radians(90.0)),
    }


def rotate(robot, rows: list[dict], queries, header, args) -> None:
    """The other rotations, outer loop over the rotation so that each rotation's grid is built once
    and shared by the queries (the roadmap keeps the last few grids); a query stops at its first
    executable rotation."""
    open_rows = [(r, q) for r, q in zip(rows, queries) if r["fixed_status"] != "executable"]
    tallies: dict[int, Counter[str]] = {r["index"]: Counter() for r, _ in open_rows}
    for psi in fixed_rotations(args.rotations)[1:]:
        for row, query in open_rows:
            if row["solved_at_deg"] != "":
                continue
            rpy = rotated_rpy(query.rpy, psi)
            row["rotations_tried"] += 1
            proved = roadmap_infeasible(robot, query, header, rpy)
            if proved is not None:
                tallies[row["index"]][proved] += 1
                continue
            if row["planner_runs"] >= args.planner_runs:
                tallies[row["index"]]["roadmap not infeasible, planner budget spent"] += 1
                continue
            row["planner_runs"] += 1
            s, r, t, ok = plan_at(robot, query, header, rpy, args)
            row["rotated_s"] += t
            tallies[row["index"]][verdict(s, r) if s != "executable" or ok else "executable, analysis disagrees"] += 1
            if ok:
                row["solved_at_deg"] = round(math.degrees(psi))
        print(f"  {math.degrees(psi):.0f} deg done", file=sys.stderr, flush=True)
    for row, _ in open_rows:
        row["rotated_verdicts"] = "; ".join(f"{k} x{n}" for k, n in tallies[row["index"]].most_common())


def arguments(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--file", type=Path, default=QUERY_FILE)
    parser.add_argument("--csv", type=Path, default=None, help="default: bench/results/orientation-premise-<set>.csv")
    parser.add_argument("--tool", choices=("identity", "turned-x90"), nargs="+", default=["identity", "turned-x90"])
    parser.add_argument(
        "--fixed-from",
        type=Path,
        default=None,
        help="the identity tool's fixed-orientation answers from this roadmap_answers.py CSV instead of planning them",
    )
    parser.add_argument("--rotations", type=int, default=36)
    parser.add_argument(
        "--planner-runs", type=int, default=6, help="planner runs per query at rotations the roadmap leaves open"
    )
    parser.add_argument("--order", type=int, default=3)
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--population", type=int, default=100)
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--bounds", type=float, default=1.0)
    parser.add_argument("--only", type=int, nargs="+", default=None, help="just these query indices (no CSV)")
    return parser.parse_args(argv)


def main(argv=None) -> int:
    args = arguments(argv)
    name = args.file.stem.removeprefix("queries-")
    if args.csv is None and args.only is None:
        tools_part = "" if len(args.tool) > 1 else f"-{args.tool[0]}"
        args.csv = RESULTS / f"orientation-premise-{name}{tools_part}.csv"
    header, queries = load(args.file)
    if args.only:
        queries = [q for q in queries if q.index in args.only]
    robots = tools(bezga.Robot.preset(header["preset"]))
    rows = []
    for tool in args.tool:
        known = {}
        if args.fixed_from is not None and tool == "identity":
            with args.fixed_from.open() as f:
                known = {int(r["index"]): r for r in csv.DictReader(f)}
        mine = [fixed_row(robots[tool], tool, q, header, args, known.get(q.index)) for q in queries]
        print(f"{tool}: fixed rotation done", file=sys.stderr, flush=True)
        rotate(robots[tool], mine, queries, header, args)
        for r in mine:
            print(
                f"{tool} query {r['index']:3d}: {r['fixed_status']:<11} solved at {r['solved_at_deg'] or '-'} "
                f"({r['rotations_tried']} rotations, {r['rotated_s']:.1f} s) {r['rotated_verdicts']}",
                file=sys.stderr,
                flush=True,
            )
        rows += mine
    if args.csv is not None:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with args.csv.open("w", newline="") as f:
            writer = csv.DictWriter(f, list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    print(f"{name}: {args.rotations} fixed rotations about the tool axis, planner order {args.order}, one thread")
    print("| tool | queries | executable fixed | not executable fixed | of those, executable at another rotation |")
    print("|---|---:|---:|---:|---:|")
    for tool in args.tool:
        mine = [r for r in rows if r["tool"] == tool]
        bad = [r for r in mine if r["fixed_status"] != "executable"]
        solved = [r for r in bad if r["solved_at_deg"] != ""]
        which = ", ".join(f"{r['index']} at {r['solved_at_deg']} deg" for r in solved)
        print(
            f"| {tool} | {len(mine)} | {len(mine) - len(bad)} | {len(bad)} | {len(solved)}"
            + (f" ({which})" if solved else "")
            + " |"
        )
        fact = max(r["wrist_fact_rad"] for r in mine)
        print(f"  {tool}: largest theta1..5 change at the start for psi = 90 deg: {fact:.2e} rad", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
