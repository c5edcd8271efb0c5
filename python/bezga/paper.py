"""The seed's experiments (sections 4.1-4.4) and the runs behind ``bezga plan`` and ``bezga survey``.

``run_paper`` does what ``bezga paper`` does: under both presets (``paper``, faithful, and
``paper-limited``) it surveys the straight line, plans orders 2-4 without an obstacle, plans the three
obstacle cases of Table 5, plans each of those six cases again with the ``executable`` objective and
analyses both paths (bezga.analyse_path: one continuous IK branch, margins, whole-arm clearance), and
writes figures (bezga.plots), one MCAP log per run (bezga.log) and ``summary.md`` (bezga.summary)
with the seed's numbers beside bezga's.

Ctrl-C during a run raises KeyboardInterrupt after the interrupted run's log is written; the
exception's ``log_path`` attribute then names that log.
"""

from __future__ import annotations

import dataclasses
import datetime
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

from .config import SEED_GOAL, SEED_START, RunConfig
from .executable import ExecutableReport
from .result import PlanResult
from .robot import Robot
from .scenario import Box, GAConfig, Scenario
from .survey import Survey, straight_line, survey
from . import summary as _summary

__all__ = ["PRESETS", "QUICK", "SEED_OBSTACLES", "SEED_ORDERS", "ExecutableCase", "ObstacleCase", "PaperRun", "PlanRun",
           "PresetRun",
           "RunProgress", "paper_settings", "run_paper", "run_plan", "run_survey"]

PRESETS = ("paper", "paper-limited")
SEED_ORDERS = (2, 3, 4)
SEED_POINTS = 1000
SEED_OBSTACLES = {  # Table 5; the order-2 box with its x corners in order (PAPER-NOTES note 7)
    2: Box(min=(-0.2, 0.1, -0.3), max=(0.0, 0.5, 0.6)),
    3: Box(min=(0.2, 0.3, 0.3), max=(0.4, 0.5, 0.6)),
    4: Box(min=(-0.1, 0.0, 0.3), max=(0.4, 0.4, 0.5)),
}
QUICK = {"population": 12, "generations": 6, "points": 120}
"""``--quick``: a smoke test of the whole pipeline in seconds, not a reproduction."""


# -- progress -------------------------------------------------------------------------------------


class RunProgress:
    """A rich progress bar on stderr: one bar for the runs, one for the current run's generations.

    ``quiet`` silences it (and ``note``). Use as a context manager; ``run(label, generations)``
    returns the callback to hand to ``Planner.plan``.
    """

    def __init__(self, runs: int, *, quiet: bool = False):
        self.quiet = quiet
        self._total = runs
        self._bar = None

    def __enter__(self) -> RunProgress:
        if not self.quiet:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._bar = Progress(TextColumn("{task.description:<28}"), BarColumn(), MofNCompleteColumn(),
                                 TextColumn("{task.fields[info]}"), TimeElapsedColumn(),
                                 console=Console(stderr=True))
            self._bar.__enter__()
            self._runs = self._bar.add_task("runs", total=self._total, info="")
            self._gens = self._bar.add_task("generations", total=1, info="", visible=False)
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)
            self._bar = None

    def run(self, label: str, generations: int):
        bar = self._bar
        if bar is None:
            return None
        bar.reset(self._gens, total=generations, description=label, visible=True, info="")

        def progress(generation: int, best: float, mean: float) -> bool:
            bar.update(self._gens, completed=min(int(generation), generations), info=f"best {best:g}, mean {mean:.1f}")
            return True

        return progress

    def finish_run(self, text: str | None = None) -> None:
        if self._bar is not None:
            self._bar.advance(self._runs)
            if text:
                self._bar.console.print(text, highlight=False, markup=False)

    def note(self, text: str) -> None:
        if self._bar is not None:
            self._bar.console.print(text, highlight=False, markup=False)


# -- bezga paper ----------------------------------------------------------------------------------


@dataclass
class ObstacleCase:
    """One of Table 5's cases: the box, the no-obstacle path scored against it, and the new path."""

    order: int
    box: Box
    before: PlanResult = field(repr=False)
    after: PlanResult = field(repr=False)


@dataclass
class ExecutableCase:
    """One case of 4.2 or 4.3 planned again with the executable objective; both paths analysed."""

    label: str  # "order 3", "order 3 + box"
    order: int
    box: Box | None
    seed: PlanResult = field(repr=False)  # the seed objective's path (4.2 or 4.3)
    seed_report: ExecutableReport = field(repr=False)
    executable: PlanResult = field(repr=False)  # the executable objective's path
    executable_report: ExecutableReport = field(repr=False)
    executable_seed_fitness: float = float("nan")  # fitness (7) of the executable objective's path


@dataclass
class PresetRun:
    """Sections 4.1-4.4 under one robot preset, and the executable-path comparison."""

    preset: str
    robot: Robot
    survey: Survey = field(repr=False)
    straight: PlanResult = field(repr=False)
    free: dict[int, PlanResult] = field(default_factory=dict, repr=False)
    obstacle: dict[int, ObstacleCase] = field(default_factory=dict, repr=False)
    straight_report: ExecutableReport | None = field(default=None, repr=False)
    executable: list[ExecutableCase] = field(default_factory=list, repr=False)
    figures: list[Path] = field(default_factory=list)
    logs: list[Path] = field(default_factory=list)


@dataclass
class PaperRun:
    """Everything ``bezga paper`` did."""

    out: Path
    quick: bool
    ga: GAConfig
    points: int
    presets: list[PresetRun]
    summary: Path
    wall_time: float
    version: str
    date: str
    start: tuple[float, float, float] = SEED_START
    goal: tuple[float, float, float] = SEED_GOAL
    orders: tuple[int, ...] = SEED_ORDERS
    safe_distance: float = 0.05
    reduction: float = -1.0


def paper_settings(*, quick: bool = False, seed: int = 0, threads: int = 0) -> tuple[GAConfig, int]:
    """The GA settings and point count of ``bezga paper``: Table 3 and n = 1000, or ``QUICK``."""
    if quick:
        ga = GAConfig(population=QUICK["population"], generations=QUICK["generations"], seed=seed, threads=threads)
        return ga, QUICK["points"]
    return GAConfig(seed=seed, threads=threads), SEED_POINTS


def run_paper(out, *, quick: bool = False, seed: int = 0, threads: int = 0, quiet: bool = False,
              presets=PRESETS) -> PaperRun:
    """Reproduce the seed's sections 4.1-4.4 into the folder ``out``; returns what was done."""
    import bezga

    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ga, points = paper_settings(quick=quick, seed=seed, threads=threads)
    runs = []
    with RunProgress(len(presets) * 4 * len(SEED_ORDERS), quiet=quiet) as progress:
        for name in presets:
            runs.append(_paper_preset(bezga.Planner, name, Robot.preset(name), ga, points, out / name, progress))
    run = PaperRun(out=out, quick=quick, ga=ga, points=points, presets=runs, summary=out / "summary.md",
                   wall_time=time.perf_counter() - t0, version=bezga.__version__, date=_now())
    _write_text(run.summary, _summary.paper_summary(run))
    return run


def _paper_preset(Planner, name: str, robot: Robot, ga: GAConfig, points: int, folder: Path,
                  progress: RunProgress) -> PresetRun:
    from . import plots

    logs = folder / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    base = Scenario(start=SEED_START, goal=SEED_GOAL, points=points)
    line = survey(robot, straight_line(base.start, base.goal, points), base.rpy)
    planner = Planner(robot, base, ga)
    straight = planner.straight_line()
    run = PresetRun(preset=name, robot=robot, survey=line, straight=straight)
    run.logs.append(_log(logs / "straight-line.mcap", straight, robot, base, ga, name, "4.1 straight line"))

    for order in SEED_ORDERS:  # 4.2
        result, path = _plan(planner, order, f"{name}: order {order}", logs / f"order{order}.mcap",
                             robot, base, ga, name, "4.2 no obstacle", progress)
        run.free[order] = result
        run.logs.append(path)
    for order in SEED_ORDERS:  # 4.3
        box = SEED_OBSTACLES[order]
        scenario = dataclasses.replace(base, obstacles=(box,))
        boxed = Planner(robot, scenario, ga)
        before = boxed.evaluate(run.free[order].control_points)
        after, path = _plan(boxed, order, f"{name}: order {order}, box", logs / f"order{order}-obstacle.mcap",
                            robot, scenario, ga, name, "4.3 obstacle", progress)
        run.obstacle[order] = ObstacleCase(order, box, before, after)
        run.logs.append(path)
    _executable_cases(Planner, run, base, ga, logs, progress)

    # The figures, numbered as the seed's.
    def fig(filename: str) -> Path:
        path = folder / filename
        run.figures.append(path)
        return path

    a, b = _fmt(SEED_START), _fmt(SEED_GOAL)
    plots.plot_line_3d(line, fig("fig03-straight-line.png"),
                       f"Straight line A{a} → B{b}, {name}: {line.total} configurations")
    plots.plot_availability(line.available, fig("fig04-straight-line-configurations.png"),
                            f"Configurations along the straight line, {name}")
    plots.plot_fitness({f"order {o}": run.free[o] for o in SEED_ORDERS}, fig("fig05-fitness.png"))
    plots.plot_path_3d({"straight line": straight, **{f"order {o}": run.free[o] for o in SEED_ORDERS}},
                       fig("fig06-08a-paths.png"))
    for figure, order in zip((6, 7, 8), SEED_ORDERS):
        r = run.free[order]
        plots.plot_availability(r.available, fig(f"fig{figure:02d}b-order{order}-configurations.png"),
                                f"Order {order}, {name}: {r.total_available} configurations")
    for (avoid, fitness), order in zip(((9, 10), (11, 12), (13, 14)), SEED_ORDERS):
        case = run.obstacle[order]
        plots.plot_avoidance(case.before, case.after, case.box, base.safe_distance,
                             fig(f"fig{avoid:02d}-order{order}-avoidance.png"))
        plots.plot_fitness_and_availability(case.after, fig(f"fig{fitness:02d}-order{order}-obstacle.png"),
                                            f"Order {order} with the box, {name}")
    plots.plot_joint_angles({f"order {o}": run.free[o] for o in SEED_ORDERS}, fig("fig15a-joint-angles.png"))
    plots.plot_joint_angles({f"order {o}": run.obstacle[o].after for o in SEED_ORDERS},
                            fig("fig15b-joint-angles-obstacle.png"))
    # Beyond the seed: the joint angles along each path's best continuous branch, both objectives.
    for suffix, boxed, what in (("a", False, "no obstacle"), ("b", True, "with the box")):
        cases = [c for c in run.executable if (c.box is not None) == boxed]
        reports = {}
        for c in cases:
            reports[f"{c.label}, seed objective"] = c.seed_report
            reports[f"{c.label}, executable objective"] = c.executable_report
        plots.plot_joint_angles(reports, fig(f"fig16{suffix}-executable-joint-angles.png"),
                                f"Joint angles along the best continuous IK branch, {what}, {name} "
                                f"(a line ends where the branch breaks)")
        if not boxed:
            plots.plot_path_3d({f"{c.label}, {objective}": result for c in cases
                                for objective, result in (("seed", c.seed), ("executable", c.executable))},
                               fig("fig17a-executable-paths.png"),
                               title=f"Paths of the seed objective and the executable objective, {name}")
    for c in (c for c in run.executable if c.box is not None):
        plots.plot_avoidance(c.seed, c.executable, c.box, base.safe_distance,
                             fig(f"fig17b-order{c.order}-executable-avoidance.png"),
                             f"Order {c.order} with the box, {name}: the seed objective's path and the executable one",
                             names=("(a) seed objective", "(b) executable objective"))
    return run


def _executable_cases(Planner, run: PresetRun, base: Scenario, ga: GAConfig, logs: Path,
                      progress: RunProgress) -> None:
    """Beyond the seed (PAPER-NOTES notes 11, 12): each case of 4.2 and 4.3 planned again with the
    executable objective, and both paths judged by the same independent analysis."""
    robot, name = run.robot, run.preset
    run.straight_report = run.straight.analyse(robot, base)
    executable_ga = dataclasses.replace(ga, objective="executable")
    for boxed in (False, True):
        for order in SEED_ORDERS:
            box = SEED_OBSTACLES[order] if boxed else None
            scenario = dataclasses.replace(base, obstacles=(box,)) if boxed else base
            seed_path = run.obstacle[order].after if boxed else run.free[order]
            label = f"order {order}" + (" + box" if boxed else "")
            stem = f"order{order}" + ("-obstacle" if boxed else "") + "-executable"
            result, path = _plan(Planner(robot, scenario, executable_ga), order, f"{name}: {label}, executable",
                                 logs / f"{stem}.mcap", robot, scenario, executable_ga, name,
                                 "beyond the seed: executable objective", progress)
            run.logs.append(path)
            seed_fitness = Planner(robot, scenario, ga).evaluate(result.control_points).best_fitness
            run.executable.append(ExecutableCase(label, order, box, seed_path, seed_path.analyse(robot, scenario),
                                                 result, result.analyse(robot, scenario), seed_fitness))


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


def run_plan(config: RunConfig, out=None, *, quiet: bool = False) -> PlanRun:
    """Plan every order of a run file into ``out`` (default: the file's ``output``)."""
    import bezga
    from . import plots

    t0 = time.perf_counter()
    out = Path(out) if out is not None else config.output
    logs_dir = out / "logs"
    logs_dir.mkdir(parents=True, exist_ok=True)
    robot, scenario, ga = config.robot, config.scenario, config.ga
    planner = bezga.Planner(robot, scenario, ga)
    straight = planner.straight_line()
    logs = [_log(logs_dir / "straight-line.mcap", straight, robot, scenario, ga, robot.name, "straight line")]
    results: dict[int, PlanResult] = {}
    with RunProgress(len(config.orders), quiet=quiet) as progress:
        for order in config.orders:
            results[order], path = _plan(planner, order, f"order {order}", logs_dir / f"order{order}.mcap",
                                         robot, scenario, ga, robot.name, "plan", progress)
            logs.append(path)

    figures: list[Path] = []

    def fig(filename: str) -> Path:
        figures.append(out / filename)
        return out / filename

    labelled = {f"order {o}": r for o, r in results.items()}
    plots.plot_fitness(labelled, fig("fitness.png"))
    plots.plot_path_3d({"straight line": straight, **labelled}, fig("paths.png"), obstacles=scenario.obstacles,
                       safe_distance=scenario.safe_distance)
    plots.plot_availability(straight.available, fig("straight-line-configurations.png"),
                            f"Straight line: {straight.total_available} configurations")
    for order, r in results.items():
        plots.plot_fitness_and_availability(r, fig(f"order{order}.png"), f"Order {order}")
        if len(scenario.obstacles) == 1:
            plots.plot_avoidance(straight, r, scenario.obstacles[0], scenario.safe_distance,
                                 fig(f"order{order}-avoidance.png"))
    plots.plot_joint_angles({"straight line": straight, **labelled}, fig("joint-angles.png"))

    if config.source and Path(config.source).is_file():
        shutil.copyfile(config.source, out / "config.toml")
    summary_path = out / "summary.md"
    wall = time.perf_counter() - t0
    _write_text(summary_path, _summary.plan_summary(config, straight, results, figures=figures, logs=logs, out=out,
                                                    version=bezga.__version__, date=_now(), wall_time=wall))
    return PlanRun(config=config, out=out, straight=straight, results=results, figures=figures, logs=logs,
                   summary=summary_path, wall_time=wall)


# -- bezga survey ---------------------------------------------------------------------------------


def run_survey(robot: Robot, start=SEED_START, goal=SEED_GOAL, *, points: int = SEED_POINTS, rpy=(0.0, 0.0, 0.0),
               out=None) -> tuple[Survey, list[Path]]:
    """The straight line's survey (section 4.1) and, with ``out``, its figures (like Figures 3 and 4)."""
    line = survey(robot, straight_line(start, goal, points), rpy)
    figures: list[Path] = []
    if out is not None:
        from . import plots

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        title = f"A{_fmt(start)} → B{_fmt(goal)}, {robot.name}"
        figures = [out / "survey-line.png", out / "survey-configurations.png"]
        plots.plot_line_3d(line, figures[0], f"{title}: {line.total} configurations")
        plots.plot_availability(line.available, figures[1], f"Configurations, {title}")
    return line, figures


# -- helpers --------------------------------------------------------------------------------------


def _plan(planner, order: int, label: str, log_path: Path, robot, scenario, ga, preset: str, experiment: str,
          progress: RunProgress) -> tuple[PlanResult, Path]:
    """One GA run, logged; on Ctrl-C the partial run is logged before the interrupt goes on."""
    try:
        result = planner.plan(order, progress=progress.run(label, ga.generations))
    except KeyboardInterrupt as exc:
        partial = getattr(exc, "partial_result", None)
        if isinstance(partial, PlanResult):
            exc.log_path = _log(log_path, partial, robot, scenario, ga, preset, experiment)
        raise
    path = _log(log_path, result, robot, scenario, ga, preset, experiment)
    progress.finish_run(f"{label}: {result.summary().partition(': ')[2]}")
    return result, path


def _log(path: Path, result: PlanResult, robot, scenario, ga, preset: str, experiment: str) -> Path:
    from .log import write_log

    write_log(path, result, robot=robot, scenario=scenario, ga=ga,
              extra={"robot_preset": preset, "experiment": experiment, "label": path.stem})
    return path


def _write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


def _now() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")
