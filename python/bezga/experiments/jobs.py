"""The generic jobs behind ``bezga plan`` and ``bezga survey``, and what every run shares.

``run_plan`` plans every order of a run file (bezga.io.config) into one folder: one MCAP log per run
(bezga.io.log), figures (bezga.viz.plots) and ``summary.md`` (bezga.experiments.summary); every run whose status is
"executable" (PlanResult.status) also gets its time-optimal trajectory (bezga.trajectory), in its log and
as ``logs/<run>-trajectory.csv`` and ``.parquet`` beside it; no other run gets one. ``run_survey`` surveys a
straight line. ``RunProgress``, ``plan_logged`` and ``write_log_for`` are shared with the seed's
experiments in bezga.experiments.paper.

Ctrl-C during a run raises KeyboardInterrupt after the interrupted run's log is written; the
exception's ``log_path`` attribute then names that log.
"""

from __future__ import annotations

import datetime
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..io.config import SEED_GOAL, SEED_START, RunConfig
from ..io.files import copy_atomic, make_folder, write_text
from ..result import PlanResult
from ..robot import Robot
from ..survey import Survey, straight_line, survey
from . import summary as _summary

__all__ = [
    "SEED_POINTS",
    "PlanRun",
    "RunProgress",
    "check_plan",
    "plan_logged",
    "run_plan",
    "run_survey",
    "trajectory_for",
    "write_log_for",
]

SEED_POINTS = 1000


# -- progress -------------------------------------------------------------------------------------


class RunProgress:
    """Progress on stderr while the runs go: live bars in a terminal, plain lines otherwise.

    In a terminal: one bar for the runs and one for the current run's generations, cleared when
    the runs are done (the results are printed once, on stdout, by the command). Without a
    terminal (a pipe, a file, CI) there are no bars, which would come out hard-wrapped and
    truncated: one plain line per finished run instead, "run 2 of 3 done: order 3 (1.2 s)".
    ``quiet`` silences both. Use as a context manager; ``run(label, generations)`` returns the
    callback to hand to ``Planner.plan``.
    """

    def __init__(self, runs: int, *, quiet: bool = False, stream=None):
        self.quiet = quiet
        self._total = runs
        self._done = 0
        self._bar = None
        self._stream = stream  # None: sys.stderr when the progress starts
        self._label = ""
        self._started = 0.0

    def __enter__(self) -> RunProgress:
        import sys

        if self._stream is None:
            self._stream = sys.stderr
        if not self.quiet and _is_terminal(self._stream):
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._bar = Progress(
                TextColumn("{task.description:<28}"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[info]}"),
                TimeElapsedColumn(),
                console=Console(file=self._stream),
                transient=True,
            )
            self._bar.__enter__()
            self._runs = self._bar.add_task("runs", total=self._total, info="")
            self._gens = self._bar.add_task("generations", total=1, info="", visible=False)
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)
            self._bar = None

    def run(self, label: str, generations: int):
        self._label, self._started = label, time.perf_counter()
        bar = self._bar
        if bar is None:
            return None
        bar.reset(self._gens, total=generations, description=label, visible=True, info="")

        def progress(generation: int, best: float, mean: float) -> bool:
            bar.update(self._gens, completed=min(int(generation), generations), info=f"best {best:g}, mean {mean:.1f}")
            return True

        return progress

    def finish_run(self) -> None:
        self._done += 1
        if self._bar is not None:
            self._bar.advance(self._runs)
        elif not self.quiet:
            self._plain(
                f"run {self._done} of {self._total} done: {self._label} ({time.perf_counter() - self._started:.1f} s)"
            )

    def note(self, text: str) -> None:
        if self._bar is not None:
            self._bar.console.print(text, highlight=False, markup=False)
        elif not self.quiet:
            self._plain(text)

    def _plain(self, text: str) -> None:
        print(text, file=self._stream, flush=True)


def _is_terminal(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # no isatty, or closed
        return False


# -- bezga plan -----------------------------------------------------------------------------------


@dataclass
class PlanRun:
    """Everything ``bezga plan`` did."""

    config: RunConfig
    out: Path
    straight: PlanResult = field(repr=False)
    results: dict[int, PlanResult] = field(repr=False)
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
    checks the GA's own memory again when it plans (cpp/src/memory.cpp)."""
    import bezga

    from .. import _core
    from .._machine import check_fits
    from ..io.log import LOG_BYTES_PER_POINT, check_loggable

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
    """Plan every order of a run file into ``out`` (default: the file's ``output``)."""
    import bezga

    from ..viz import plots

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
        if len(scenario.obstacles) == 1:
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
        lines += _summary.run_lines(label, result, trajectory, [_relative(f, out) for f in written])
    summary_path = out / "summary.md"
    wall = time.perf_counter() - t0
    write_text(
        summary_path,
        _summary.plan_summary(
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


def _relative(path: Path, root: Path) -> str:
    try:
        return Path(path).relative_to(root).as_posix()
    except ValueError:
        return str(path)


# -- bezga survey ---------------------------------------------------------------------------------


def run_survey(
    robot: Robot, start=SEED_START, goal=SEED_GOAL, *, points: int = SEED_POINTS, rpy=(0.0, 0.0, 0.0), out=None
) -> tuple[Survey, list[Path]]:
    """The straight line's survey (section 4.1) and, with ``out``, its figures (like Figures 3 and 4)."""
    line = survey(robot, straight_line(start, goal, points), rpy)
    figures: list[Path] = []
    if out is not None:
        from ..viz import plots

        out = make_folder(out)
        title = f"A{format_vector(start)} → B{format_vector(goal)}, {robot.name}"
        figures = [out / "survey-line.png", out / "survey-configurations.png"]
        plots.plot_line_3d(line, figures[0], f"{title}: {line.total} configurations")
        plots.plot_availability(line.available, figures[1], f"Configurations, {title}")
    return line, figures


# -- helpers --------------------------------------------------------------------------------------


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
            exc.log_path = write_log_for(log_path, partial, robot, scenario, ga, preset, experiment)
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


def format_vector(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


def now_text() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")
