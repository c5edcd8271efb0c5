"""``bezga plan`` for a seven-joint arm (a run file's ``[robot]`` a RedundantRobot: preset "iiwa14", or a
seven-joint URDF such as the Panda's): every order planned with RedundantRobot.plan (joint 7 as the path's
redundancy parameter, docs/redundant-arms.md) into one folder.

Per order: the MCAP log (the sub-arm's plan as for six joints, with the seven joints, the joint-7 profile
and the seven-joint status in ``/config``'s ``extra.seven_joint``, and the seven-joint trajectory on
``/trajectory`` and ``/arm/joints`` when the status is executable), ``logs/order<k>-trajectory.csv`` and
``.parquet`` for an executable plan only, and the figures that read the same for seven joints (fitness,
paths, the seven joint angles with joint 7's limits). ``summary.md`` and the printed line say the
seven-joint status and reason, the same everywhere (RedundantPlanResult.status).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from ..io.config import RunConfig
from ..io.files import copy_atomic, make_folder, write_text
from ..redundant_plan import RedundantPlanResult
from ..report.redundancy import redundancy_profile
from ..report.tables import ga_text, limits_text
from ..report.text import interrupted, relative, status_text, vector
from .plan_summary import files_section, run_line
from .progress import RunProgress
from .runs import now_text

__all__ = ["run_seven_plan", "seven_extra", "seven_logged_plan", "seven_run_lines", "seven_summary"]


def seven_trajectory(result: RedundantPlanResult, robot):
    """The seven-joint trajectory (robot's limits, 250 Hz) when the status is executable, else None."""
    if result.status != "executable" or result.plan.interrupted:
        return None
    return result.trajectory(robot)


def seven_logged_plan(result: RedundantPlanResult):
    """The plan a seven-joint run's log holds: the sub-arm's, with the seven-joint status and reason
    (joint 7's own step check included), the same as every other output of the run."""
    return dataclasses.replace(result.plan, status=result.status, reason=result.reason)


def seven_extra(result: RedundantPlanResult, robot, label: str) -> dict:
    """What a seven-joint run's log carries beside the sub-arm's plan (``/config``'s ``extra``)."""
    return {
        "robot_preset": robot.name,
        "experiment": "plan",
        "label": label,
        "seven_joint": {
            "robot": robot.name,
            "arm": robot._table(),  # the seven-joint arm, from which a reader rebuilds the logged sub-arm
            "redundancy_kind": robot.redundancy_kind,
            "status": result.status,
            "reason": result.reason,
            "joints": np.asarray(result.joints, dtype=float),
            "redundancy": np.asarray(result.redundancy, dtype=float),
            "max_joint_step": result.max_joint_step,
            "largest_redundancy_step": result.largest_redundancy_step,
        },
    }


def seven_run_lines(label: str, result: RedundantPlanResult, trajectory=None, files=()) -> list[str]:
    """What ``bezga plan`` prints for one seven-joint run: the seven-joint status and reason, joint 7's
    profile, the trajectory it wrote or why none, then each warning."""
    head = f"{label}: {status_text(result)}{interrupted(result.plan)}"  # type: ignore[arg-type]  # its status and reason
    return run_line(head, redundancy_profile(result).text(), result, trajectory, files, joints_note=" over 7 joints")


def seven_summary(
    config: RunConfig,
    results: dict,
    trajectories: dict,
    *,
    figures=(),
    logs=(),
    out=None,
    version="",
    date="",
    wall_time=None,
) -> str:
    """summary.md for a seven-joint ``bezga plan``: each order's seven-joint status and reason, joint 7's
    profile, the trajectory's duration."""
    robot, s, ga = config.robot, config.scenario, config.ga
    out_dir = Path(out) if out is not None else None
    lines = [f"# bezga plan: {config.source or 'run'}", ""]
    lines.append(
        f"bezga {version}, {date}. Robot `{robot.name}` (seven joints, {robot.ik_method}; planned with joint 7 "
        f"as the path's redundancy parameter): {limits_text(robot)}. A{vector(s.start)} → B{vector(s.goal)} m, "
        f"rpy {vector(s.rpy)} rad, {s.points} points. GA: {ga_text(ga)}, seed {ga.seed}."
        + (f" Wall time {wall_time:.1f} s." if wall_time is not None else "")
    )
    lines += [
        "",
        "| order | status | reason | joint 7 range (rad) | largest joint-7 step (rad) | step limit (rad) | trajectory (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    for order, r in results.items():
        profile = redundancy_profile(r)
        traj = trajectories.get(order)
        duration = f"{traj.duration:.3f}" if traj is not None else "none (not executable)"
        lines.append(
            f"| {order}{interrupted(r.plan)} | {r.status} | {r.reason or '—'} | {profile.range_text()} | "
            f"{profile.largest_step:.4g} | {profile.step_limit:.4g} | {duration} |"
        )
        lines += [f"|  | warning: {w} |  |  |  |  |  |" for w in r.warnings]
    lines.append("")
    lines += files_section(figures, logs, out_dir)
    return "\n".join(lines)


def plot_seven_joints(results: dict, robot, path: Path) -> Path:
    """The seven joint angles of each order along the path, joint 7's limits dashed."""
    from matplotlib.figure import Figure

    from ..viz import common

    fig = Figure(figsize=(7, 11))
    axes = fig.subplots(7, 1, sharex=True)
    for order, r in results.items():
        s = np.linspace(0.0, 1.0, len(r.joints))
        for j, ax in enumerate(axes):
            ax.plot(s, np.degrees(r.joints[:, j]), label=f"order {order}")
    for j, ax in enumerate(axes):
        ax.set_ylabel(f"J{j + 1} (°)")
    axes[6].axhline(np.degrees(robot.lower[6]), linestyle="--", color="grey")
    axes[6].axhline(np.degrees(robot.upper[6]), linestyle="--", color="grey")
    axes[-1].set_xlabel("path parameter s")
    axes[0].legend(loc="upper right", fontsize="small")
    fig.suptitle(f"{robot.name}: joint angles (joint 7 the redundancy)")
    return common.save(fig, path)


def run_seven_plan(config: RunConfig, out=None, *, quiet: bool = False):
    """Plan every order of a seven-joint run file into ``out`` (default: the file's ``output``)."""
    import bezga

    from ..io.log import write_log
    from ..viz import plots
    from .plan import PlanRun

    t0 = time.perf_counter()
    out = Path(out) if out is not None else config.output
    logs_dir = make_folder(out / "logs")
    robot, scenario, ga = config.robot, config.scenario, config.ga
    if not isinstance(robot, bezga.RedundantRobot):
        raise TypeError(f"run_seven_plan plans a seven-joint arm, got {type(robot).__name__}")
    results: dict[int, RedundantPlanResult] = {}
    trajectories, trajectory_files, lines, logs = {}, [], [], []
    with RunProgress(len(config.orders), quiet=quiet) as progress:
        for order in config.orders:
            label = f"order {order}"
            result = robot.plan(scenario, ga, order, config.segments, progress=progress.run(label, ga.generations))
            progress.finish_run()
            results[order] = result
            trajectory = seven_trajectory(result, robot)
            log = write_log(
                logs_dir / f"order{order}.mcap",
                seven_logged_plan(result),
                robot=result.sub_arm,
                scenario=result.plan.scenario,
                ga=ga,
                trajectory=trajectory,
                seven_joint_arm=robot,
                extra=seven_extra(result, robot, f"order{order}"),
            )
            logs.append(log)
            written = []
            if trajectory is not None:
                trajectories[order] = trajectory
                written = [
                    trajectory.write_csv(log.with_name(f"{log.stem}-trajectory.csv")),
                    trajectory.write_parquet(log.with_name(f"{log.stem}-trajectory.parquet")),
                ]
                trajectory_files += written
            lines += seven_run_lines(label, result, trajectory, [relative(f, out) for f in written])

    figures: list[Path] = []

    def fig(filename: str) -> Path:
        figures.append(out / filename)
        return out / filename

    labelled = {f"order {o}": r.plan for o, r in results.items()}
    plots.plot_fitness(labelled, fig("fitness.png"))
    plots.plot_path_3d(labelled, fig("paths.png"), obstacles=scenario.obstacles, safe_distance=scenario.safe_distance)
    plot_seven_joints(results, robot, fig("joint-angles.png"))
    if config.source and Path(config.source).is_file():
        copy_atomic(config.source, out / "config.toml")
    summary_path = out / "summary.md"
    wall = time.perf_counter() - t0
    write_text(
        summary_path,
        seven_summary(
            config,
            results,
            trajectories,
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
        straight=None,
        results=results,
        figures=figures,
        logs=logs,
        summary=summary_path,
        wall_time=wall,
        trajectories={f"order {o}": t for o, t in trajectories.items()},
        trajectory_files=trajectory_files,
        lines=lines,
    )
