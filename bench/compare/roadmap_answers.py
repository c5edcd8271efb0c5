#!/usr/bin/env python3
"""The roadmap's answers and the executable planner's status on a committed query set.

    taskset -c 0 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/roadmap_answers.py
    taskset -c 0 env OMP_NUM_THREADS=1 .venv/bin/python bench/compare/roadmap_answers.py \
        --file bench/compare/queries-paper-limited-down.json   # -> roadmap-answers-paper-limited-down.csv

Per query: the roadmap's verdict (code, time: grid build vs search), then
Planner(objective="executable").plan(order) and its status, judged by bezga.analyse_path at the
same density as compare_planners.py (success = executable and whole-arm clearance > 0, the share
>= delta beside it), each query at its own fixed orientation (the file's rpy, or the query's).
On the first set, every query that some method solved in the earlier per-query CSVs
(bench/results/compare-planners-*.csv, made on that set) is checked: it must be solved here, and
never called infeasible. Every "infeasible" is cross-checked by counterexample from the bezga.roadmap module (the
straight line, then the executable objective's GA without the roadmap; column "refuted" says what
either found, empty when neither found an executable path clear of the boxes), and the count of
refuted ones is printed. Writes bench/results/roadmap-answers-<set>.csv (<set>: the query file's
name without "queries-") and a markdown report.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from queries import QUERY_FILE, executable_ga, load, query_scene, timed_plan

import bezga
from bezga.roadmap import counterexample

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent / "results"


def solved_before(index_key="index") -> set[int]:
    """Queries some method solved in the earlier runs (any *_success column true)."""
    solved = set()
    for path in sorted(RESULTS.glob("compare-planners-*.csv")):
        with path.open() as f:
            for row in csv.DictReader(f):
                if any(v == "True" for k, v in row.items() if k.endswith("_success")):
                    solved.add(int(row[index_key]))
    return solved


@dataclass(frozen=True)
class Answer:
    """One query's answers: the roadmap's, the executable planner's, and the analysis that judges it."""

    roadmap: bezga.Roadmap
    result: bezga.PlanResult
    report: bezga.ExecutableReport
    seconds: float  # the planner's wall time
    tool_clearance: float  # m: the path's points (the tool alone) against the boxes
    refuted: str | None  # what the cross-check of an infeasible answer found; None when nothing did


def answer(query, header, robot, args) -> Answer:
    """The roadmap and Planner(objective="executable") on one query, judged by bezga.analyse_path."""
    scene = query_scene(query, header, args.points)
    roadmap = bezga.roadmap(robot, scene)
    result, seconds = timed_plan(robot, scene, executable_ga(args, query.seed), args.order)
    report = bezga.analyse_path(
        robot, result.path, rpy=query.rpy, obstacles=query.boxes, safe_distance=header["safe_distance"]
    )
    tool = np.inf
    for b in query.boxes:
        gap = np.maximum(np.maximum(np.asarray(b.min) - result.path, result.path - np.asarray(b.max)), 0.0)
        tool = min(tool, float(np.linalg.norm(gap, axis=1).min()))
    # An infeasible claim must survive the straight line and the GA run without the roadmap.
    refuted = (
        counterexample(
            robot, scene, population=args.population // 2, generations=args.generations // 2, seed=query.seed
        )
        if result.status == "infeasible"
        else None
    )
    return Answer(roadmap, result, report, seconds, tool, refuted)


def run(query, header, robot, args) -> dict:
    """One query's CSV row."""
    a = answer(query, header, robot, args)
    roadmap, result, report = a.roadmap, a.result, a.report
    return {
        "index": query.index,
        "boxes": len(query.boxes),
        "roadmap_code": roadmap.code,
        "roadmap_clear": roadmap.clear,
        "roadmap_cached": roadmap.cached,
        "roadmap_build_s": roadmap.build_time,
        "roadmap_search_s": roadmap.search_time,
        "roadmap_s": roadmap.time,
        "status": result.status,
        "plan_s": a.seconds,
        "ga_s": a.seconds - result.roadmap_time,
        "generations": result.generations_run,
        "evaluations": result.evaluations,
        "executable": bool(report.executable),
        "arm_clearance": float(report.arm_clearance),
        "tool_clearance": a.tool_clearance,
        "success": bool(report.executable) and float(report.arm_clearance) > 0.0,
        "segments": result.segments,
        "warnings": len(result.warnings),
        "reason": result.reason,
        "refuted": a.refuted or "",
    }


def arguments(argv=None) -> argparse.Namespace:
    """The command line; arguments([]) gives the committed runs' settings."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--file", type=Path, default=QUERY_FILE)
    parser.add_argument(
        "--csv",
        type=Path,
        default=None,
        help="default: bench/results/roadmap-answers-<set>.csv (not written with --only)",
    )
    parser.add_argument("--order", type=int, default=3)
    parser.add_argument("--points", type=int, default=1000)
    parser.add_argument("--population", type=int, default=100)
    parser.add_argument("--generations", type=int, default=100)
    parser.add_argument("--bounds", type=float, default=1.0)
    parser.add_argument("--queries", type=int, default=None)
    parser.add_argument("--only", type=int, nargs="+", default=None, help="just these query indices")
    return parser.parse_args(argv)


def main(argv=None) -> int:
    args = arguments(argv)
    if args.csv is None and args.only is None:
        args.csv = RESULTS / f"roadmap-answers-{args.file.stem.removeprefix('queries-')}.csv"
    header, queries = load(args.file)
    robot = bezga.Robot.preset(header["preset"])
    rows = []
    for q in [q for q in queries if q.index in args.only] if args.only else queries[: args.queries]:
        rows.append(run(q, header, robot, args))
        r = rows[-1]
        print(
            f"query {q.index:3d}: {r['roadmap_code']:<22} {r['status']:<11} segments {r['segments']:3d} "
            f"success {r['success']:d} {r['plan_s'] * 1e3:8.1f} ms",
            file=sys.stderr,
            flush=True,
        )
    if args.csv is not None:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with args.csv.open("w", newline="") as f:
            writer = csv.DictWriter(f, list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
    # The earlier CSVs were made on the first set: their indices mean nothing for another file.
    before = solved_before() if args.file.resolve() == QUERY_FILE.resolve() else set()
    done = {r["index"] for r in rows}
    ok = [r for r in rows if r["status"] == "executable"]
    infeasible = [r for r in rows if r["status"] == "infeasible"]
    missed = sorted(i for i in before & done if not next(r for r in rows if r["index"] == i)["success"])
    wrongly = sorted(r["index"] for r in infeasible if r["index"] in before)
    print(
        f"order {args.order}, population {args.population}, generations {args.generations}, bounds {args.bounds:g} m, "
        f"{args.points} points, one thread; bezga {bezga.__version__}\n"
    )
    print("| answer | queries | success (executable, clearance > 0) | clearance >= δ | median time (ms) | p90 (ms) |")
    print("|---|---:|---:|---:|---:|---:|")
    for label, group in (
        ("executable", ok),
        ("infeasible", infeasible),
        ("not-found", [r for r in rows if r["status"] == "not-found"]),
    ):
        times = [r["plan_s"] * 1e3 for r in group]
        print(
            f"| {label} | {len(group)} | {sum(r['success'] for r in group)} | "
            f"{sum(r['success'] and r['arm_clearance'] >= header['safe_distance'] for r in group)} | "
            f"{np.median(times) if times else float('nan'):.1f} | {np.percentile(times, 90) if times else float('nan'):.1f} |"
        )
    print(
        f"\nsolved by some method before: {len(before & done)}; solved here: {sum(r['success'] for r in rows)}; "
        f"of those solved before, missed here: {missed or 'none'}; called infeasible but solved before: {wrongly or 'none'}"
    )
    refuted = [r for r in infeasible if r["refuted"]]
    print(
        f"infeasible answers cross-checked by the straight line and the GA without the roadmap: {len(infeasible)}, "
        f"refuted: " + ("; ".join(f"query {r['index']} ({r['refuted']})" for r in refuted) or "none")
    )
    chains = [r for r in rows if r["segments"] > 1]
    print(
        f"composite paths (segments > 1): {len(chains)}: "
        + (
            ", ".join(f"query {r['index']} ({r['segments']} segments, success {r['success']:d})" for r in chains)
            or "none"
        )
    )
    print("\n| verdict | queries |\n|---|---:|")
    for code, count in Counter(r["roadmap_code"] for r in rows).most_common():
        print(f"| {code} | {count} |")
    build = [r["roadmap_build_s"] * 1e3 for r in rows if not r["roadmap_cached"]]
    search = [r["roadmap_search_s"] * 1e3 for r in rows]
    ga = [r["ga_s"] * 1e3 for r in ok]
    print(
        f"\ngrid build (once, uncached): {', '.join(f'{b:.0f}' for b in build)} ms; roadmap search per query: median "
        f"{np.median(search):.1f} ms, p90 {np.percentile(search, 90):.1f} ms; GA after the roadmap (executable answers): "
        f"median {np.median(ga) if ga else float('nan'):.1f} ms"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
