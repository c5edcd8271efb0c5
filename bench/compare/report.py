#!/usr/bin/env python3
"""The comparison's markdown report from its per-query rows (compare_planners.py), or from its CSV:

python3 bench/compare/report.py bench/results/compare-planners-paper-limited.csv
"""

from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import numpy as np

SAFE_DISTANCE = 0.05  # the query file's; repeated so a CSV can be reported alone

# (label, success key, prefix of time and quality keys, joint-length key, clearance key)
FIXED_ORIENTATION = [
    ("straight line", "line_success", "line", "line_joint_length", "line_arm_clearance"),
    ("bezga, seed objective", "paper_success", "paper", "paper_joint_length", "paper_arm_clearance"),
    ("bezga, executable objective", "exec_success", "exec", "exec_joint_length", "exec_arm_clearance"),
]
RRT = [
    (
        "RRT-Connect: collision-free joint path",
        "rrt_collision_free",
        "rrt",
        "rrt_own_joint_length",
        "rrt_joint_clearance",
    ),
    ("RRT-Connect: executable at the fixed orientation", "rrt_success", "rrt", "rrt_joint_length", "rrt_arm_clearance"),
]


def fmt(x, digits=3) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def median(rows, key) -> float:
    values = [r[key] for r in rows if isinstance(r.get(key), float)]
    return float(np.median(values)) if values else float("nan")


def methods(rows):
    return FIXED_ORIENTATION + (RRT if any("rrt_found" in r for r in rows) else [])


def main_table(rows, safe_distance) -> list[str]:
    titles = (
        "method",
        "success",
        "and clearance >= δ",
        "median time (s)",
        "p90 time (s)",
        "Cartesian length (m)",
        "joint length (rad)",
        "min clearance (m)",
        "largest turn (deg)",
    )
    lines = ["| " + " | ".join(titles) + " |", "|---|" + "---:|" * (len(titles) - 1)]
    for label, success, prefix, joint_key, clearance_key in methods(rows):
        ok = [r for r in rows if r.get(success) is True]
        cleared = sum(1 for r in ok if r[clearance_key] >= safe_distance)
        times = [r[f"{prefix}_time_s"] for r in rows]
        lines.append(
            "| "
            + " | ".join(
                (
                    label,
                    f"{len(ok)}/{len(rows)}",
                    f"{cleared}/{len(rows)}",
                    fmt(float(np.median(times))),
                    fmt(float(np.percentile(times, 90))),
                    fmt(median(ok, f"{prefix}_cartesian_length")),
                    fmt(median(ok, joint_key)),
                    fmt(median(ok, clearance_key)),
                    fmt(median(ok, f"{prefix}_largest_turn_deg")),
                )
            )
            + " |"
        )
    return lines


def failure_table(rows) -> list[str]:
    """Why the fixed-orientation judgements failed: no unbroken branch (and where its best stretch ends), or a collision."""
    lines = [
        "| method | failed | no unbroken branch (coverage < 1) | median coverage then | ends at reach or limits | "
        "ends at a joint jump | executable but colliding |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for label, success, prefix, _, _ in methods(rows):
        if success == "rrt_collision_free":
            continue
        failed = [r for r in rows if r.get(success) is not True]
        judged = [r for r in failed if f"{prefix}_executable" in r and f"{prefix}_coverage" in r]
        broken = [r for r in judged if r[f"{prefix}_executable"] is not True]
        colliding = [r for r in judged if r[f"{prefix}_executable"] is True]
        cause = lambda c: sum(r.get(f"{prefix}_break") == c for r in broken)  # noqa: E731
        lines.append(
            f"| {label} | {len(failed)} | {len(broken)} | {fmt(median(broken, f'{prefix}_coverage'))} | "
            f"{cause('limits')} | {cause('step')} | {len(colliding)} |"
        )
    return lines


def notes(rows) -> list[str]:
    fixed = [success for _, success, *_ in FIXED_ORIENTATION] + (
        ["rrt_success"] if any("rrt_found" in r for r in rows) else []
    )
    none = [r["index"] for r in rows if not any(r.get(s) is True for s in fixed)]
    out = [
        f"- Solved at the fixed orientation by no method: {len(none)} queries"
        + (f" ({', '.join(str(int(i)) for i in none)})." if none else ".")
    ]
    if any("rrt_found" in r for r in rows):
        exec_ok = {r["index"] for r in rows if r.get("exec_success") is True}
        joint_ok = {r["index"] for r in rows if r.get("rrt_collision_free") is True}
        out.append(
            f"- Executable objective vs RRT-Connect's collision-free joint paths: both {len(exec_ok & joint_ok)}, "
            f"only bezga {len(exec_ok - joint_ok)}, only RRT-Connect {len(joint_ok - exec_ok)}, "
            f"neither {len(rows) - len(exec_ok | joint_ok)}."
        )
        errors = [r["rrt_orientation_error_deg"] for r in rows if isinstance(r.get("rrt_orientation_error_deg"), float)]
        if errors:
            out.append(
                f"- RRT-Connect's tool orientation, largest error along each joint path: median {fmt(float(np.median(errors)))} deg, "
                f"p90 {fmt(float(np.percentile(errors, 90)))} deg, max {fmt(max(errors))} deg (over {len(errors)} paths)."
            )
        found = sum(1 for r in rows if r.get("rrt_found") is True)
        out.append(
            f"- RRT-Connect reported a solution within the time limit for {found}/{len(rows)}; the dense "
            f"re-check of the whole arm confirmed {len(joint_ok)}."
        )
    return out


def answers_table(rows) -> list[str]:
    """The executable objective's answers: status counts, the roadmap's reasons, and the
    time per query split into the roadmap (obstacle pass and search; the grid is built once) and the GA."""
    rows = [r for r in rows if "exec_status" in r]
    if not rows:
        return []
    lines = [
        "| executable objective's answer | queries | success | median time (ms) | p90 (ms) | "
        "median roadmap (ms) | median GA and chains (ms) |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for status in ("executable", "infeasible", "not-found"):
        group = [r for r in rows if r["exec_status"] == status]
        if not group:
            continue
        ms = lambda key: [1e3 * r[key] for r in group]  # noqa: E731
        lines.append(
            f"| {status} | {len(group)} | {sum(r.get('exec_success') is True for r in group)} | "
            f"{fmt(float(np.median(ms('exec_time_s'))))} | {fmt(float(np.percentile(ms('exec_time_s'), 90)))} | "
            f"{fmt(float(np.median(ms('exec_roadmap_s'))))} | {fmt(float(np.median(ms('exec_ga_s'))))} |"
        )
    infeasible = [r for r in rows if r["exec_status"] == "infeasible"]
    if infeasible:
        refuted = [r for r in infeasible if r.get("exec_refuted_by")]
        lines += [
            "",
            f"- Every infeasible answer ({len(infeasible)}) was cross-checked by the straight line, the seed's "
            f"objective, RRT-Connect (when run) and the executable objective's GA without the roadmap; refuted: "
            + ("; ".join(f"query {r['index']} by {r['exec_refuted_by']}" for r in refuted) or "none")
            + ".",
        ]
    codes = {}
    for r in rows:
        codes[r["exec_code"]] = codes.get(r["exec_code"], 0) + 1
    lines += ["", "| roadmap verdict | queries |", "|---|---:|"]
    lines += [f"| {code} | {count} |" for code, count in sorted(codes.items(), key=lambda kv: -kv[1])]
    builds = [1e3 * r["roadmap_build_s"] for r in rows if r.get("roadmap_build_s", 0.0) > 0.0]
    if builds:
        lines += [
            "",
            f"- The roadmap's grid (this robot and orientation) was built {len(builds)} time(s): "
            f"{', '.join(fmt(b) for b in builds)} ms; every other query reused it.",
        ]
    return lines


def markdown(rows, safe_distance=SAFE_DISTANCE) -> str:
    answers = answers_table(rows)
    return "\n".join(
        main_table(rows, safe_distance)
        + [""]
        + failure_table(rows)
        + [""]
        + (answers + [""] if answers else [])
        + notes(rows)
    )


def parse(value: str):
    if value in ("True", "False"):
        return value == "True"
    if value == "":
        return None
    try:
        return float(value)
    except ValueError:
        return value


def load_rows(path) -> list[dict]:
    with Path(path).open(newline="") as f:
        return [{k: v for k, v in ((k, parse(v)) for k, v in r.items()) if v is not None} for r in csv.DictReader(f)]


def float_rows(rows) -> list[dict]:
    """Numbers as floats, as a CSV round trip gives them, so both paths report alike."""
    return [
        {k: float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v for k, v in r.items()}
        for r in rows
    ]


if __name__ == "__main__":
    print(markdown(load_rows(sys.argv[1])))
