"""One GA run as every command makes it: planned with progress, logged (with its time-optimal
trajectory when its status is "executable"), and logged even when Ctrl-C stops it.

Ctrl-C during a run raises KeyboardInterrupt after the interrupted run's log is written; the
exception's ``log_path`` attribute then names that log.
"""

from __future__ import annotations

import datetime
from pathlib import Path

from ..result import PlanResult
from .progress import RunProgress

__all__ = ["now_text", "plan_logged", "trajectory_for", "write_log_for"]


def plan_logged(
    planner,
    order: int,
    label: str,
    log_path: Path,
    robot,
    scenario,
    ga,
    preset: str,
    experiment: str,
    progress: RunProgress,
    segments: int | str = "auto",
) -> tuple[PlanResult, Path]:
    """One GA run, logged; on Ctrl-C the partial run is logged before the interrupt goes on."""
    try:
        result = planner.plan(order, segments, progress=progress.run(label, ga.generations))
    except KeyboardInterrupt as exc:
        partial = getattr(exc, "partial_result", None)
        if isinstance(partial, PlanResult):
            logged = write_log_for(log_path, partial, robot, scenario, ga, preset, experiment)
            exc.log_path = logged  # type: ignore[attr-defined]  # the CLI names it (bezga.cli.main)
        raise
    path = write_log_for(log_path, result, robot, scenario, ga, preset, experiment)
    progress.finish_run()
    return result, path


def write_log_for(path: Path, result: PlanResult, robot, scenario, ga, preset: str, experiment: str) -> Path:
    """The run's log, with its time-optimal trajectory when the status is executable (a complete run only)."""
    from ..io.log import write_log

    trajectory = None if result.interrupted else trajectory_for(result, robot, scenario)
    write_log(
        path,
        result,
        robot=robot,
        scenario=scenario,
        ga=ga,
        trajectory=trajectory,
        extra={"robot_preset": preset, "experiment": experiment, "label": path.stem},
    )
    return path


def trajectory_for(result: PlanResult, robot, scenario):
    """The time-optimal trajectory (robot's limits, 250 Hz) along the path's executable branch; None
    unless the result's status is "executable" (a controller may run nothing else)."""
    if result.status != "executable":
        return None
    return result.trajectory(robot, scenario=None if result.scenario is not None else scenario)


def now_text() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")
