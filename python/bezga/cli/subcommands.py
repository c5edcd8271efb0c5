"""Each command of the command line: its input checked inside ``user_input``, its work done by the
library (bezga.commands, bezga.experiments.paper, bezga.batch, bezga.viz), its lines printed."""

from __future__ import annotations

import os
import sys

from .errors import PROG, existing_file, options, output_folder, printable_text, user_input
from .signals import batch_signals


def paper_command(args) -> int:
    from ..experiments import paper

    with user_input():
        with options("seed", "threads"):
            paper.paper_settings(quick=args.quick, seed=args.seed, threads=args.threads)  # GAConfig's checks
        out = output_folder(args.out)
        run = paper.run_paper(out, quick=args.quick, seed=args.seed, threads=args.threads, quiet=args.quiet)
    if not args.quiet:
        figures = sum(len(p.figures) for p in run.presets)
        logs = sum(len(p.logs) for p in run.presets)
        print(f"wrote {run.summary}, {figures} figures and {logs} logs under {out} in {run.wall_time:.1f} s")
    return 0


def plan_command(args) -> int:
    from ..commands.plan import check_plan, run_plan
    from ..io.config import load_config

    with user_input():
        config = load_config(args.file, plan_overrides(args))
        check_plan(config)  # reach, memory, log size: refused before any folder or file is made
        out = output_folder(args.out) if args.out is not None else output_folder(str(config.output))
        run = run_plan(config, out, quiet=args.quiet)
    if not args.quiet:
        for line in run.lines:
            print(line)
        print(
            f"wrote {run.summary}, {len(run.figures)} figures, {len(run.logs)} logs and "
            f"{len(run.trajectory_files)} trajectory files under {out} in {run.wall_time:.1f} s"
        )
    return 0


QUICK_PLAN = {"ga.population": 12, "ga.generations": 6, "scenario.points": 120}
"""``bezga plan --quick``: the settings of ``bezga paper --quick``, a smoke test rather than a plan."""


def plan_overrides(args) -> dict:
    """The run-file keys the options of ``bezga plan`` replace: {option: (key, value)}."""
    overrides = {}
    if args.quick:
        overrides.update({f"--quick ({key})": (key, value) for key, value in QUICK_PLAN.items()})
    for option, key, value in (
        ("--objective", "ga.objective", args.objective),
        ("--seed", "ga.seed", args.seed),
        ("--points", "scenario.points", args.points),
        ("--order", "orders", args.order),
    ):
        if value is not None:
            overrides.pop(f"--quick ({key})", None)  # the explicit option wins over --quick's value
            overrides[option] = (key, value)
    return overrides


def toml_value(text: str):
    """An option's text read as a TOML value (``7`` an integer, ``0.5`` a number), else the text as a
    string, so that the run file's own rules check it and word the error."""
    import tomllib

    try:
        return tomllib.loads(f"value = {text}")["value"]
    except (tomllib.TOMLDecodeError, KeyError):
        return text


def survey_command(args) -> int:
    from ..commands.survey import run_survey
    from ..report.text import vector
    from ..robot import Robot
    from ..scenario import Scenario
    from ..survey import why_none

    with user_input():
        value = args.robot
        if value.endswith(".urdf"):
            robot = Robot.from_urdf(value)
        elif value.endswith(".toml") or os.path.lexists(value):
            robot = Robot.from_toml(value)
        else:
            robot = Robot.preset(value)
        with options("start", "goal", "rpy", "points"):
            s = Scenario(start=args.start, goal=args.goal, rpy=args.rpy, points=args.points)  # Scenario's checks
        out = output_folder(args.out) if args.out else None
        line, figures = run_survey(robot, s.start, s.goal, points=s.points, rpy=s.rpy, out=out)
    print(f"robot {robot.name}: straight line A{vector(s.start)} -> B{vector(s.goal)}, rpy {vector(s.rpy)}")
    print(line.report())
    for reason in why_none(robot, line, s.rpy):
        print(f"note: {reason}")
    for path in figures:
        print(f"wrote {path}")
    return 0


def show_command(args) -> int:
    from ..io.log import summarise_log

    with user_input():
        existing_file(args.log)
        text = summarise_log(args.log)
    print(text)
    return 0


def plot_command(args) -> int:
    from ..io.log import read_log_bundle
    from ..viz.plots import plot_log

    with user_input():
        existing_file(args.log)
        read_log_bundle(args.log)  # a damaged or foreign file is bad input, not a bug
        out = output_folder(args.out)
        written = plot_log(args.log, out)
    for path in written:
        print(f"wrote {path}")
    return 0


def animate_command(args) -> int:
    from ..viz.animate import animate_log

    with user_input():
        existing_file(args.log)
        path, frames = animate_log(args.log, args.out, fps=args.fps)
    print(f"wrote {path} ({frames} frames at {args.fps:g} fps)")
    return 0


def batch_command(args) -> int:
    from ..batch import run_batch

    with batch_signals():
        try:
            with user_input(), options("workers", "address", "engine"):
                run = run_batch(
                    args.queries,
                    args.config,
                    args.out,
                    engine=args.engine,
                    workers=args.workers,
                    address=args.address,
                    quiet=args.quiet,
                    retry_failed=args.retry_failed,
                )
        except KeyboardInterrupt as exc:
            stopped = getattr(exc, "batch_run", None)
            kept = (
                f"; {stopped.written} of {stopped.queries} rows kept in {stopped.results}, rerun to finish"
                if stopped
                else ""
            )
            print(f"\n{PROG}: interrupted{printable_text(kept)}", file=sys.stderr)
            return 130
    if not args.quiet:
        how = {"inprocess": "one query after the other", "threads": "a pool of threads"}.get(run.engine, "Ray tasks")
        retry = " (kept on a rerun; --retry-failed plans them again)" if run.failed else ""
        print(
            f"wrote {run.results}: {run.queries} queries, {run.failed} failed{retry}; ran {run.ran}, "
            f"{run.skipped} already done, with --engine {args.engine} ({how}) in {run.wall_time:.1f} s"
        )
    return 0
