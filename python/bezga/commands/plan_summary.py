"""What ``bezga plan`` writes about its runs: the line per run it prints and the plan's ``summary.md``."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..experiments.paper_results import SEED_ROBOTS, SEED_SMOOTHNESS_RAD
from ..report.tables import (
    box_text,
    clearance_text,
    executable_cells,
    ga_text,
    limits_text,
    result_row,
    smoothness_table,
    smoothness_text,
    status_section,
)
from ..report.text import (
    POINTS_NOTE,
    SINGULAR_NOTE,
    interrupted,
    link,
    number,
    orientation_freedom,
    plural,
    status_text,
    vector,
)
from ..scenario import Box

if TYPE_CHECKING:  # pragma: no cover
    from ..io.config import RunConfig
    from ..result import PlanResult

__all__ = ["files_section", "plan_summary", "run_line", "run_lines"]


def run_lines(label: str, result: PlanResult, trajectory=None, files=()) -> list[str]:
    """What ``bezga plan`` prints for one run: its status and reason, the path's numbers, the
    trajectory it wrote or why none, then each warning on its own line."""
    measures = [] if result.objective == "executable" else [f"fitness (7) {number(result.best_fitness)}"]
    measures += [
        f"{result.total_available} available configurations",
        plural(result.switches, "switch", "switches"),
        f"{plural(result.gaps, 'point')} with none",
    ]
    if _has_shapes(result):  # each obstacle named, as the status names it
        named = result.obstacle_clearances()
        measures.append("min clearance " + ", ".join(f"{name} {c:.3f}" for name, c in named) + " m")
    elif len(result.min_clearance):
        measures.append("min clearance " + ", ".join(f"{c:.3f}" for c in result.min_clearance) + " m")
    head = f"{label}: {status_text(result)}{interrupted(result)}"
    return run_line(head, ", ".join(measures), result, trajectory, files)


def run_line(head: str, measures: str, result, trajectory=None, files=(), joints_note: str = "") -> list[str]:
    """One run's printed lines, six joints or seven: ``head`` (label, status and reason), its measures,
    the trajectory it wrote (``joints_note`` after its duration, e.g. " over 7 joints") or why none,
    then each of the result's warnings on its own line."""
    if trajectory is not None:
        written = f" written to {' and '.join(files)}" if files else ""
        outcome = f"trajectory {trajectory.duration:.3f} s{joints_note}{written}"
    else:
        outcome = f"no trajectory file (status {result.status}: only an executable path gets one)"
    return [f"{head}; {measures}; {outcome}"] + [f"  warning: {w}" for w in result.warnings]


def files_section(figures, logs, out_dir: Path | None) -> list[str]:
    """summary.md's "Files" section: the figures and the logs, linked relative to ``out_dir``."""
    if not (figures or logs):
        return []
    lines = ["## Files", ""]
    if figures:
        lines.append("- figures: " + ", ".join(link(f, out_dir) for f in figures))
    if logs:
        lines.append("- logs: " + ", ".join(link(f, out_dir) for f in logs))
    return lines + [""]


def _has_shapes(r: PlanResult) -> bool:
    return r.scenario is not None and any(not isinstance(o, Box) for o in r.scenario.obstacles)


def plan_summary(
    config: RunConfig,
    straight: PlanResult,
    results: dict[int, PlanResult],
    *,
    figures=(),
    logs=(),
    out=None,
    version: str = "",
    date: str = "",
    wall_time: float | None = None,
) -> str:
    """summary.md for ``bezga plan``: each path's status, reason and warnings; one row per order, the
    straight line first; the executable-path analysis and the smoothness table."""
    s, ga = config.scenario, config.ga
    out_dir = Path(out) if out is not None else None
    labelled_results = [("straight line", straight)] + [(f"order {o}", r) for o, r in results.items()]
    orientation = (
        f"rpy {vector(s.rpy)} rad"
        + (f" at A, goal_rpy {vector(s.goal_rpy)} rad at B" if s.goal_rpy is not None else "")
        + orientation_freedom(s)
    )
    lines = [f"# bezga plan: {config.source or 'run'}", ""]
    lines.append(
        f"bezga {version}, {date}. Robot `{config.robot.name}`: {limits_text(config.robot)}. "
        f"A{vector(s.start)} → B{vector(s.goal)} m, {orientation}, {s.points} points"
        f"{' (arc-length spacing)' if s.arc_length else ''}. GA: {ga_text(ga)}, seed {ga.seed}."
        + (f" Wall time {wall_time:.1f} s." if wall_time is not None else "")
    )
    if s.obstacles:
        lines.append("")
        lines.append(
            f"Obstacles (safe distance {s.safe_distance:g} m, reduction {s.reduction:g}): "
            + ", ".join(box_text(b) for b in s.obstacles)
            + "."
        )
    lines += ["", POINTS_NOTE, ""]
    lines += status_section(labelled_results)
    score = (
        "max fitness (7)"
        if ga.objective == "paper"
        else "objective score (`executable`; the status says what it means)"
    )
    lines += [
        "",
        f"| order | status | {score} | best generation | control points P1… | total available | route | "
        "switches | gap points | feasible" + (" | min clearance (m) | points within δ" if s.obstacles else "") + " |",
        "|---|---|---|---|---|---|---|---|---|---|" + ("---|---|" if s.obstacles else ""),
    ]
    for label, r in [("1 (straight line)", straight)] + [(str(o), r) for o, r in results.items()]:
        row = result_row(label, None, r, status=True)
        if s.obstacles:
            row += f" {clearance_text(r)} | {r.points_near_obstacles} |"
        lines.append(row)
    lines += [
        "",
        f"## What the analysis measured (objective `{ga.objective}`)",
        "",
        "`bezga.analyse_path` of each path (docs/executable.md): the best IK branch from A to B, its "
        "coverage and joint steps, the singularity margins and the whole-arm clearance along it. The "
        "status column is the result's own (above); these are the numbers behind it.",
        "",
        "| path | status | branch | coverage | largest step (rad) | joint length (rad) | path length (m) "
        f"| wrist margin | elbow margin (m) | shoulder margin (m) | arm clearance (m) | {score} |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    singular = False
    for label, r in labelled_results:
        report = r.analyse(config.robot, None if r.scenario is not None else s)  # the scenario it was planned for
        singular |= report.crosses_wrist_singularity
        cells = [label + interrupted(r), *executable_cells(report, r.best_fitness, r)]
        lines.append("| " + " | ".join(cells) + " |")
    if singular:
        lines += ["", SINGULAR_NOTE]
    lines += ["", "## Smoothness", ""]
    labelled = [(label, config.robot.name, r) for label, r in labelled_results]
    lines += smoothness_table(labelled)
    seed_step = SEED_SMOOTHNESS_RAD if config.robot.name in SEED_ROBOTS else None  # only the seed's arm compares
    lines += ["", smoothness_text(labelled, s.points, seed_step=seed_step), ""]
    lines += files_section(figures, logs, out_dir)
    return "\n".join(lines)
