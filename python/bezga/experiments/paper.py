"""The seed's experiments (sections 4.1-4.4): what ``bezga paper`` does.

``run_paper`` does what ``bezga paper`` does: under both presets (``paper``, faithful, and
``paper-limited``) it surveys the straight line, plans orders 2-4 without an obstacle, plans the three
obstacle cases of Table 5, plans each of those six cases again with the ``executable`` objective and
analyses both paths (bezga.analyse_path: one continuous IK branch, margins, whole-arm clearance), and
writes figures (bezga.viz.plots), one MCAP log per run (bezga.io.log; the log of a result whose status
is executable carries its time-optimal trajectory and the arm for Foxglove, no other log does) and
``summary.md`` (bezga.experiments.summary) with the seed's numbers beside bezga's. One video (bezga.viz.animate) shows the arm along the seed's order-3 obstacle
case under ``paper-limited``: ``paper-limited/arm-order3-obstacle.gif``.

Ctrl-C during a run raises KeyboardInterrupt after the interrupted run's log is written; the
exception's ``log_path`` attribute then names that log.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

from ..commands.progress import RunProgress
from ..commands.runs import now_text, plan_logged, write_log_for
from ..io.config import SEED_GOAL, SEED_POINTS, SEED_START
from ..io.files import make_folder, write_text
from ..report.text import vector
from ..robot import Robot
from ..scenario import Box, GAConfig, Scenario
from ..survey import straight_line, survey
from .paper_results import ExecutableCase, ObstacleCase, PaperRun, PresetRun
from .summary import paper_summary

__all__ = [
    "PRESETS",
    "QUICK",
    "SEED_OBSTACLES",
    "SEED_ORDERS",
    "ExecutableCase",
    "ObstacleCase",
    "PaperRun",
    "PresetRun",
    "paper_settings",
    "run_paper",
]

PRESETS = ("paper", "paper-limited")
SEED_ORDERS = (2, 3, 4)
SEED_OBSTACLES = {  # Table 5; the order-2 box with its x corners in order (docs/paper.md reading 7)
    2: Box(min=(-0.2, 0.1, -0.3), max=(0.0, 0.5, 0.6)),
    3: Box(min=(0.2, 0.3, 0.3), max=(0.4, 0.5, 0.6)),
    4: Box(min=(-0.1, 0.0, 0.3), max=(0.4, 0.4, 0.5)),
}
QUICK = {"population": 12, "generations": 6, "points": 120}
"""``--quick``: a smoke test of the whole pipeline, not a reproduction. The planning takes a second or
two; drawing the same 42 figures as the full run does not get cheaper with fewer points, and is
over 80% of the time (cProfile: matplotlib's savefig, mostly tick and text layout of the joint and
avoidance panels), so the whole --quick run takes about a minute on two idle cores."""


def paper_settings(*, quick: bool = False, seed: int = 0, threads: int = 0) -> tuple[GAConfig, int]:
    """The GA settings and point count of ``bezga paper``: Table 3 and n = 1000, or ``QUICK``."""
    if quick:
        ga = GAConfig(population=QUICK["population"], generations=QUICK["generations"], seed=seed, threads=threads)
        return ga, QUICK["points"]
    return GAConfig(seed=seed, threads=threads), SEED_POINTS


def run_paper(
    out, *, quick: bool = False, seed: int = 0, threads: int = 0, quiet: bool = False, presets=PRESETS
) -> PaperRun:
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
    _animate_obstacle_case(runs)
    run = PaperRun(
        out=out,
        quick=quick,
        ga=ga,
        points=points,
        presets=runs,
        summary=out / "summary.md",
        wall_time=time.perf_counter() - t0,
        version=bezga.__version__,
        date=now_text(),
    )
    write_text(run.summary, paper_summary(run))
    return run


ANIMATION_FPS = 10  # a short, small GIF: about 14 frames for the 1.3 s of the seed's order-3 obstacle case


def _animate_obstacle_case(runs: list[PresetRun]) -> None:
    """The video of the seed's order-3 obstacle case: the executable objective's path if it has a
    trajectory, else the seed objective's; under paper-limited (else the last preset). Nothing when
    neither path is executable (e.g. --quick)."""
    from ..io.log import read_trajectory
    from ..viz.animate import animate_log

    if not runs:
        return
    run = next((r for r in runs if r.preset == "paper-limited"), runs[-1])
    for log in (p for stem in ("order3-obstacle-executable", "order3-obstacle") for p in run.logs if p.stem == stem):
        if read_trajectory(log) is not None:
            path, _ = animate_log(log, log.parent.parent / "arm-order3-obstacle.gif", fps=ANIMATION_FPS)
            run.figures.append(path)
            return


def _paper_preset(
    Planner, name: str, robot: Robot, ga: GAConfig, points: int, folder: Path, progress: RunProgress
) -> PresetRun:
    from ..viz import plots

    logs = make_folder(folder) / "logs"
    make_folder(logs)
    base = Scenario(start=SEED_START, goal=SEED_GOAL, points=points)
    line = survey(robot, straight_line(base.start, base.goal, points), base.rpy)
    planner = Planner(robot, base, ga)
    straight = planner.straight_line()
    run = PresetRun(preset=name, robot=robot, survey=line, straight=straight)
    run.logs.append(write_log_for(logs / "straight-line.mcap", straight, robot, base, ga, name, "4.1 straight line"))

    for order in SEED_ORDERS:  # 4.2
        result, path = plan_logged(
            planner,
            order,
            f"{name}: order {order}",
            logs / f"order{order}.mcap",
            robot,
            base,
            ga,
            name,
            "4.2 no obstacle",
            progress,
        )
        run.free[order] = result
        run.logs.append(path)
    for order in SEED_ORDERS:  # 4.3
        box = SEED_OBSTACLES[order]
        scenario = dataclasses.replace(base, obstacles=(box,))
        boxed = Planner(robot, scenario, ga)
        before = boxed.evaluate(run.free[order].control_points)
        after, path = plan_logged(
            boxed,
            order,
            f"{name}: order {order}, box",
            logs / f"order{order}-obstacle.mcap",
            robot,
            scenario,
            ga,
            name,
            "4.3 obstacle",
            progress,
        )
        run.obstacle[order] = ObstacleCase(order, box, before, after)
        run.logs.append(path)
    _executable_cases(Planner, run, base, ga, logs, progress)

    # The figures, numbered as the seed's.
    def fig(filename: str) -> Path:
        path = folder / filename
        run.figures.append(path)
        return path

    a, b = vector(SEED_START), vector(SEED_GOAL)
    plots.plot_line_3d(
        line, fig("fig03-straight-line.png"), f"Straight line A{a} → B{b}, {name}: {line.total} configurations"
    )
    plots.plot_availability(
        line.available, fig("fig04-straight-line-configurations.png"), f"Configurations along the straight line, {name}"
    )
    plots.plot_fitness({f"order {o}": run.free[o] for o in SEED_ORDERS}, fig("fig05-fitness.png"))
    plots.plot_path_3d(
        {"straight line": straight, **{f"order {o}": run.free[o] for o in SEED_ORDERS}}, fig("fig06-08a-paths.png")
    )
    for figure, order in zip((6, 7, 8), SEED_ORDERS):
        r = run.free[order]
        plots.plot_availability(
            r.available,
            fig(f"fig{figure:02d}b-order{order}-configurations.png"),
            f"Order {order}, {name}: {r.total_available} configurations",
        )
    for (avoid, fitness), order in zip(((9, 10), (11, 12), (13, 14)), SEED_ORDERS):
        case = run.obstacle[order]
        plots.plot_avoidance(
            case.before, case.after, case.box, base.safe_distance, fig(f"fig{avoid:02d}-order{order}-avoidance.png")
        )
        plots.plot_fitness_and_availability(
            case.after, fig(f"fig{fitness:02d}-order{order}-obstacle.png"), f"Order {order} with the box, {name}"
        )
    plots.plot_joint_angles({f"order {o}": run.free[o] for o in SEED_ORDERS}, fig("fig15a-joint-angles.png"))
    plots.plot_joint_angles(
        {f"order {o}": run.obstacle[o].after for o in SEED_ORDERS}, fig("fig15b-joint-angles-obstacle.png")
    )
    # Beyond the seed: the joint angles along each path's best continuous branch, both objectives,
    # each case in one colour (the seed objective dashed, the executable one solid).
    for suffix, boxed, what in (("a", False, "no obstacle"), ("b", True, "with the box")):
        cases = [c for c in run.executable if (c.box is not None) == boxed]
        plots.plot_branch_joint_angles(
            {
                c.label: {
                    "seed objective": (c.seed, c.seed_report),
                    "executable objective": (c.executable, c.executable_report),
                }
                for c in cases
            },
            fig(f"fig16{suffix}-executable-joint-angles.png"),
            f"Joint angles along the best continuous IK branch, {what}, {name} (a line ends where the branch breaks)",
        )
        if not boxed:
            plots.plot_path_pairs(
                {c.label: {"seed objective": c.seed, "executable objective": c.executable} for c in cases},
                fig("fig17a-executable-paths.png"),
                title=f"Paths of the seed objective and the executable objective, {name}",
            )
    for c in run.executable:
        if c.box is None:
            continue
        plots.plot_avoidance(
            c.seed,
            c.executable,
            c.box,
            base.safe_distance,
            fig(f"fig17b-order{c.order}-executable-avoidance.png"),
            f"Order {c.order} with the box, {name}: the seed objective's path and the executable one",
            names=("(a) seed objective", "(b) executable objective"),
        )
    return run


def _executable_cases(Planner, run: PresetRun, base: Scenario, ga: GAConfig, logs: Path, progress: RunProgress) -> None:
    """Beyond the seed (docs/paper.md readings 11, 12): each case of 4.2 and 4.3 planned again with the
    executable objective, and both paths judged by the same independent analysis."""
    robot, name = run.robot, run.preset
    run.straight_report = run.straight.analyse(robot, base)
    executable_ga = dataclasses.replace(ga, objective="executable")
    for boxed in (False, True):
        for order in SEED_ORDERS:
            box = SEED_OBSTACLES[order] if boxed else None
            scenario = dataclasses.replace(base, obstacles=(SEED_OBSTACLES[order],)) if boxed else base
            seed_path = run.obstacle[order].after if boxed else run.free[order]
            label = f"order {order}" + (" + box" if boxed else "")
            stem = f"order{order}" + ("-obstacle" if boxed else "") + "-executable"
            result, path = plan_logged(
                Planner(robot, scenario, executable_ga),
                order,
                f"{name}: {label}, executable",
                logs / f"{stem}.mcap",
                robot,
                scenario,
                executable_ga,
                name,
                "beyond the seed: executable objective",
                progress,
            )
            run.logs.append(path)
            seed_fitness = Planner(robot, scenario, ga).evaluate(result.control_points).best_fitness
            run.executable.append(
                ExecutableCase(
                    label,
                    order,
                    box,
                    seed_path,
                    seed_path.analyse(robot, scenario),
                    result,
                    result.analyse(robot, scenario),
                    seed_fitness,
                )
            )
