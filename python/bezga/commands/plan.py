"""``bezga plan``: every order of a run file (bezga.io.config) planned into one folder.

One MCAP log per run (bezga.io.log), figures (bezga.viz.plots) and ``summary.md``
(bezga.commands.plan_summary); every run whose status is "executable" (PlanResult.status) also gets
its time-optimal trajectory (bezga.trajectory), in its log and as ``logs/<run>-trajectory.csv`` and
``.parquet`` beside it; no other run gets one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from ..io.config import RunConfig
from ..io.files import copy_atomic, make_folder, write_text
from ..report.text import relative
from ..result import PlanResult
from ..scenario import Box
from .plan_summary import plan_summary, run_lines
from .progress import RunProgress
from .runs import now_text, plan_logged, trajectory_for, write_log_for

__all__ = ["PlanRun", "check_plan", "run_plan"]


@dataclass
class PlanRun:
    """Everything ``bezga plan`` did."""

    config: RunConfig
    out: Path
    straight: PlanResult | None = field(repr=False)  # None for a seven-joint arm (no straight-line run)
    results: dict = field(repr=False)  # order -> PlanResult (RedundantPlanResult for a seven-joint arm)
    figures: list[Path]
    logs: list[Path]
    summary: Path
    wall_time: float
    trajectories: dict = field(default_factory=dict, repr=False)  # run label -> bezga.Trajectory (status executable)
    trajectory_files: list[Path] = field(default_factory=list)
    lines: list[str] = field(default_factory=list)  # what `bezga plan` prints: per run, its status, reason, warnings


def check_plan(config: RunConfig) -> None:
    """Refuse, before any file is made, a run file that cannot run: the Planner's checks (a start
    out of reach, ...), a log too large to write, more memory than the machine has. The core
    checks the GA's own memory again when it plans (cpp/src/planning/plan_size.cpp)."""
    import bezga

    from .. import _core
    from .._machine import check_fits
    from ..io.log import LOG_BYTES_PER_POINT, check_loggable
    from ..redundant_plan import check_redundant_plan

    if isinstance(config.robot, bezga.RedundantRobot):
        check_redundant_plan(config.robot, config.scenario, config.ga)
    else:
        bezga.Planner(config.robot, config.scenario, config.ga)
    points, ga = config.scenario.points, config.ga
    threads = _core.resolve_threads(ga.threads)  # OMP_NUM_THREADS for 0, refused beyond 1024
    for order in config.orders:  # the core's own estimate; plan() checks it again (C++ users)
        check_fits(
            _core.plan_memory_bytes(ga.population, order, points, threads),
            f"ga.population {ga.population} x scenario.points {points} at order {order}",
        )
    check_loggable(points)
    # The log as JSON and bytes at once while it is encoded, a few times the file.
    check_fits(4 * points * LOG_BYTES_PER_POINT, f"scenario.points = {points:,}: logging the run")


def run_plan(config: RunConfig, out=None, *, quiet: bool = False) -> PlanRun:
    """Plan every order of a run file into ``out`` (default: the file's ``output``); a seven-joint arm's
    through bezga.commands.plan_seven."""
    import bezga

    from ..viz import plots

    if isinstance(config.robot, bezga.RedundantRobot):
        from .plan_seven import run_seven_plan

        return run_seven_plan(config, out, quiet=quiet)

    t0 = time.perf_counter()
    out = Path(out) if out is not None else config.output
    logs_dir = make_folder(out / "logs")
    robot, scenario, ga = config.robot, config.scenario, config.ga
    planner = bezga.Planner(robot, scenario, ga)
    straight = planner.straight_line()
    logs = [write_log_for(logs_dir / "straight-line.mcap", straight, robot, scenario, ga, robot.name, "straight line")]
    results: dict[int, PlanResult] = {}
    with RunProgress(len(config.orders), quiet=quiet) as progress:
        for order in config.orders:
            results[order], path = plan_logged(
                planner,
                order,
                f"order {order}",
                logs_dir / f"order{order}.mcap",
                robot,
                scenario,
                ga,
                robot.name,
                "plan",
                progress,
                segments=config.segments,
            )
            logs.append(path)

    figures: list[Path] = []

    def fig(filename: str) -> Path:
        figures.append(out / filename)
        return out / filename

    labelled = {f"order {o}": r for o, r in results.items()}
    plots.plot_fitness(labelled, fig("fitness.png"))
    plots.plot_path_3d(
        {"straight line": straight, **labelled},
        fig("paths.png"),
        obstacles=scenario.obstacles,
        safe_distance=scenario.safe_distance,
    )
    plots.plot_availability(
        straight.available,
        fig("straight-line-configurations.png"),
        f"Straight line: {straight.total_available} configurations",
    )
    for order, r in results.items():
        plots.plot_fitness_and_availability(r, fig(f"order{order}.png"), f"Order {order}")
        if len(scenario.obstacles) == 1 and isinstance(scenario.obstacles[0], Box):
            plots.plot_avoidance(
                straight, r, scenario.obstacles[0], scenario.safe_distance, fig(f"order{order}-avoidance.png")
            )
    plots.plot_joint_angles({"straight line": straight, **labelled}, fig("joint-angles.png"))

    if config.source and Path(config.source).is_file():
        copy_atomic(config.source, out / "config.toml")
    trajectories, trajectory_files, lines = {}, [], []
    for label, result, log in [("straight line", straight, logs[0])] + [
        (f"order {o}", r, p) for (o, r), p in zip(results.items(), logs[1:])
    ]:
        trajectory = trajectory_for(result, robot, scenario)
        written = []
        if trajectory is not None:
            trajectories[label] = trajectory
            written = [
                trajectory.write_csv(log.with_name(f"{log.stem}-trajectory.csv")),
                trajectory.write_parquet(log.with_name(f"{log.stem}-trajectory.parquet")),
            ]
            trajectory_files += written
        lines += run_lines(label, result, trajectory, [relative(f, out) for f in written])
    summary_path = out / "summary.md"
    wall = time.perf_counter() - t0
    write_text(
        summary_path,
        plan_summary(
            config,
            straight,
            results,
            figures=figures,
            logs=logs,
            out=out,
            version=bezga.__version__,
            date=now_text(),
            wall_time=wall,
        ),
    )
    return PlanRun(
        config=config,
        out=out,
        straight=straight,
        results=results,
        figures=figures,
        logs=logs,
        summary=summary_path,
        wall_time=wall,
        trajectories=trajectories,
        trajectory_files=trajectory_files,
        lines=lines,
    )
