"""The command line's arguments: one subcommand each, with its options and help."""

from __future__ import annotations

import argparse

from . import subcommands
from .errors import PROG, Parser
from .subcommands import QUICK_PLAN, toml_value


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__
    from ..io.config import SEED_GOAL, SEED_START

    parser = Parser(
        prog=PROG,
        description="Point-to-point paths for 6-DOF arms: a genetic algorithm over "
        "Bézier control points (Nguyen & Nguyen's method).",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True, parser_class=Parser)

    p = sub.add_parser(
        "paper",
        help="reproduce the seed's sections 4.1-4.4 under both presets",
        description="Reproduce the seed paper's sections 4.1-4.4 under the presets `paper` "
        "(faithful) and `paper-limited`: the straight-line survey, orders 2-4 without "
        "and with Table 5's boxes, and the smoothness analysis. Writes figures, one "
        "MCAP log per run and summary.md (bezga's numbers beside the seed's).",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument(
        "--quick",
        action="store_true",
        help="a short version (small GA, few points): a smoke test; still draws every figure, "
        "which is most of its time (about a minute on two idle cores)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no messages")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="GA random seed (default 0)")
    p.add_argument(
        "--threads",
        type=int,
        default=0,
        metavar="N",
        help="GA threads (default 0: OMP_NUM_THREADS if set, else one per core)",
    )
    p.set_defaults(func=subcommands.paper_command)

    p = sub.add_parser(
        "plan",
        help="plan the orders of a run file",
        description="Plan every order listed in a TOML run file (see examples/*.toml) and write "
        "one MCAP log per run, figures and summary.md into the output folder.",
    )
    p.add_argument("file", metavar="FILE.toml", help="the run file")
    p.add_argument("--out", metavar="DIR", help="output folder (default: the file's `output`, relative to the file)")
    p.add_argument(
        "--objective",
        type=toml_value,
        metavar="NAME",
        help='instead of the file\'s ga.objective: "paper" (the seed\'s fitness) or "executable"',
    )
    p.add_argument(
        "--order",
        type=toml_value,
        nargs="+",
        metavar="N",
        help="instead of the file's orders: the Bézier orders to plan, each in [2, 10]",
    )
    p.add_argument("--seed", type=toml_value, metavar="N", help="instead of the file's ga.seed")
    p.add_argument("--points", type=toml_value, metavar="N", help="instead of the file's scenario.points")
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"a smoke test: population {QUICK_PLAN['ga.population']}, {QUICK_PLAN['ga.generations']} "
        f"generations, {QUICK_PLAN['scenario.points']} points (--points still wins)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no messages")
    p.set_defaults(func=subcommands.plan_command)

    p = sub.add_parser(
        "survey",
        help="configurations available along a straight line (section 4.1)",
        description="Survey the arm configurations along a straight line at a fixed orientation "
        "(the seed's line by default): print the intervals and totals and write "
        "figures like the seed's Figures 3 and 4.",
    )
    p.add_argument(
        "--robot",
        default="paper",
        metavar="PRESET|FILE.toml|FILE.urdf",
        help="a preset (bezga.Robot.preset_names()), a robot file or a URDF file; default paper",
    )
    p.add_argument(
        "--start",
        type=float,
        nargs=3,
        default=list(SEED_START),
        metavar=("X", "Y", "Z"),
        help="start point, metres (default the seed's A -0.1 0.2 0.7)",
    )
    p.add_argument(
        "--goal",
        type=float,
        nargs=3,
        default=list(SEED_GOAL),
        metavar=("X", "Y", "Z"),
        help="goal point, metres (default the seed's B 0.3 -0.1 0.4)",
    )
    p.add_argument("--points", type=int, default=1000, metavar="N", help="points on the line (default 1000)")
    p.add_argument(
        "--rpy",
        type=float,
        nargs=3,
        default=[0.0, 0.0, 0.0],
        metavar=("R", "P", "Y"),
        help="tool orientation roll pitch yaw, radians (default 0 0 0: R = I)",
    )
    p.add_argument(
        "--out",
        default="results/survey",
        metavar="DIR",
        help="folder for the figures (default results/survey; '' for none)",
    )
    p.set_defaults(func=subcommands.survey_command)

    p = sub.add_parser("show", help="print a log's summary", description="Print the summary of an MCAP log.")
    p.add_argument("log", metavar="LOG.mcap")
    p.set_defaults(func=subcommands.show_command)

    p = sub.add_parser("plot", help="draw a log's figures", description="Draw the figures of an MCAP log.")
    p.add_argument("log", metavar="LOG.mcap")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.set_defaults(func=subcommands.plot_command)

    p = sub.add_parser(
        "animate",
        help="a video of a log's trajectory (GIF, or MP4 with ffmpeg)",
        description="Draw the arm moving along the trajectory in an MCAP log (logs of results whose "
        "status is executable carry one): the arm as sticks and capsules in 3D with the boxes and the "
        "tool path, and the joint angles below with a moving cursor. Real time at --fps.",
    )
    p.add_argument("log", metavar="LOG.mcap")
    p.add_argument("--out", required=True, metavar="ARM.gif|ARM.mp4", help="the video: .gif (Pillow) or .mp4 (ffmpeg)")
    p.add_argument(
        "--fps", type=float, default=12.0, metavar="N", help="frames per second of trajectory time (default 12)"
    )
    p.set_defaults(func=subcommands.animate_command)

    p = sub.add_parser(
        "batch",
        help="plan every query of a table (CSV or Parquet), resumably",
        description="Plan every query of a table (CSV or Parquet: start, goal and optionally rpy, "
        "obstacles, order, seed, objective, log; see docs/batch.md) under the shared "
        "settings of a run file. Writes DIR/results.parquet (one row per query, a bad "
        "row's error in its row) and DIR/logs/<id>.mcap for the queries with log = "
        "true. Rerunning the same command skips the queries already done, failed "
        "ones too unless --retry-failed.",
    )
    p.add_argument("queries", metavar="QUERIES", help="the queries table, .csv or .parquet")
    p.add_argument(
        "--config",
        required=True,
        metavar="SETTINGS.toml",
        help="shared settings: a run file (robot, scenario defaults, ga; orders = [N]: the default order)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument(
        "--engine",
        choices=("local", "ray"),
        default="local",
        help="local (default: a pool of threads on this machine) or ray (Ray tasks)",
    )
    p.add_argument(
        "--address",
        metavar="ADDR",
        help="with --engine ray: a running cluster (auto, ray://host:10001); default a local Ray",
    )
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker threads (1: one query after the other), or the local Ray's CPUs (default: every core)",
    )
    p.add_argument(
        "--retry-failed",
        action="store_true",
        help="plan again the queries whose row in DIR failed (a rerun keeps them by default)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no messages")
    p.set_defaults(func=subcommands.batch_command)
    return parser
