"""The ``bezga`` command line (also ``python -m bezga``).

    bezga paper --out DIR [--quick] [--quiet] [--seed N] [--threads N]
    bezga plan FILE.toml [--out DIR] [--objective NAME] [--order N ...] [--seed N] [--points N] [--quick] [--quiet]
    bezga survey [--robot PRESET|FILE.toml|FILE.urdf] [--start X Y Z] [--goal X Y Z] [--points N] [--rpy R P Y] [--out DIR]
    bezga show LOG.mcap
    bezga plot LOG.mcap --out DIR
    bezga animate LOG.mcap --out ARM.gif|ARM.mp4 [--fps N]
    bezga batch QUERIES --config SETTINGS.toml --out DIR [--engine local|ray] [--address ADDR] [--workers N] [--retry-failed] [--quiet]

Exit status: 0 on success, 2 on bad input or a problem of the environment (a read-only folder, a
full disk, not enough memory, a standard output that cannot be written: one ``bezga: error:`` line
per problem on stderr, naming the file, key or row, no traceback), 130 on Ctrl-C, SIGTERM or SIGHUP
(after the interrupted run's log is written), 1 with a traceback and "please report" only for a bug
in bezga. An option given twice is refused. Everything printed passes through ``_files.printable``:
a name from a file never drives the terminal. This module only parses
arguments and checks input; the work is in bezga.experiments.paper (the seed's experiments) and bezga.commands (plan, survey).
"""

from __future__ import annotations

import argparse
import io
import os
import sys
from contextlib import contextmanager
from pathlib import Path

__all__ = ["main"]

PROG = "bezga"


class _UserError(Exception):
    """Bad input: the lines to print after ``bezga: error:``."""

    def __init__(self, lines):
        self.lines = [line for line in lines if line.strip()] or ["invalid input"]
        super().__init__("\n".join(self.lines))


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's usage errors, prefixed as every other error
        self.print_usage(sys.stderr)
        self.exit(2, f"{PROG}: error: {message}\n")


@contextmanager
def _user_input():
    """Turn the exceptions that bad input or the environment raise into a _UserError; anything else
    is a bug and propagates (to main: exit 1, "please report"). Every command runs inside it, the
    work included: a planning error from input (a start out of reach), a read-only folder, a full
    disk or too little memory is the user's to fix, not a traceback."""
    from .io.config import ConfigError

    try:
        yield
    except ConfigError as exc:
        raise _UserError(str(exc).splitlines()) from None
    except BrokenPipeError:
        raise
    except FileNotFoundError as exc:
        raise _UserError([f"no such file: {exc.filename}" if exc.filename else str(exc)]) from None
    except (ValueError, TypeError) as exc:  # bezga's documented errors for bad input
        raise _UserError(str(exc).splitlines()) from None
    except OSError as exc:  # an output folder that is a file, no permission, a full disk, ...
        reason = exc.strerror or str(exc)
        raise _UserError([f"{exc.filename}: {reason}" if exc.filename else reason]) from None
    except MemoryError:
        raise _UserError(["not enough memory for this run (make it smaller: population, points, rows)"]) from None
    except RecursionError:
        raise _UserError(["input nested too deeply"]) from None


@contextmanager
def _options(*names: str):
    """Name the option in a dataclass's message: 'points must be at least 2' -> '--points: must be at least 2'."""
    try:
        yield
    except (ValueError, TypeError) as exc:
        message = str(exc)
        name = next((n for n in names if message.startswith(n + " ")), None)
        raise ValueError(f"--{name}: {message[len(name) + 1 :]}" if name else message) from None


def _folder(path: str) -> Path:
    """The output folder, created if missing, refused unless writable (before any work)."""
    from .io.files import check_utf8_name

    out = Path(path)
    if "\0" in str(path):
        raise ValueError(f"--out {str(path)!r}: a folder name must not contain a NUL character")
    check_utf8_name(out, "output folder")
    out.mkdir(parents=True, exist_ok=True)
    if not out.is_dir():
        raise ValueError(f"{out}: not a folder")
    if not os.access(out, os.W_OK | os.X_OK):
        raise ValueError(f"{out}: the output folder is not writable")
    return out


# -- commands -------------------------------------------------------------------------------------


def _cmd_paper(args) -> int:
    from .experiments import paper

    with _user_input():
        with _options("seed", "threads"):
            paper.paper_settings(quick=args.quick, seed=args.seed, threads=args.threads)  # GAConfig's checks
        out = _folder(args.out)
        run = paper.run_paper(out, quick=args.quick, seed=args.seed, threads=args.threads, quiet=args.quiet)
    if not args.quiet:
        figures = sum(len(p.figures) for p in run.presets)
        logs = sum(len(p.logs) for p in run.presets)
        print(f"wrote {run.summary}, {figures} figures and {logs} logs under {out} in {run.wall_time:.1f} s")
    return 0


def _cmd_plan(args) -> int:
    from .commands.plan import check_plan, run_plan
    from .io.config import load_config

    with _user_input():
        config = load_config(args.file, _plan_overrides(args))
        check_plan(config)  # reach, memory, log size: refused before any folder or file is made
        out = _folder(args.out) if args.out is not None else _folder(str(config.output))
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


def _plan_overrides(args) -> dict:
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


def _toml_value(text: str):
    """An option's text read as a TOML value (``7`` an integer, ``0.5`` a number), else the text as a
    string, so that the run file's own rules check it and word the error."""
    import tomllib

    try:
        return tomllib.loads(f"value = {text}")["value"]
    except (tomllib.TOMLDecodeError, KeyError):
        return text


def _cmd_survey(args) -> int:
    from .commands.survey import run_survey
    from .report.text import vector
    from .robot import Robot
    from .scenario import Scenario
    from .survey import why_none

    with _user_input():
        value = args.robot
        if value.endswith(".urdf"):
            robot = Robot.from_urdf(value)
        elif value.endswith(".toml") or os.path.lexists(value):
            robot = Robot.from_toml(value)
        else:
            robot = Robot.preset(value)
        with _options("start", "goal", "rpy", "points"):
            s = Scenario(start=args.start, goal=args.goal, rpy=args.rpy, points=args.points)  # Scenario's checks
        out = _folder(args.out) if args.out else None
        line, figures = run_survey(robot, s.start, s.goal, points=s.points, rpy=s.rpy, out=out)
    print(f"robot {robot.name}: straight line A{vector(s.start)} -> B{vector(s.goal)}, rpy {vector(s.rpy)}")
    print(line.report())
    for reason in why_none(robot, line, s.rpy):
        print(f"note: {reason}")
    for path in figures:
        print(f"wrote {path}")
    return 0


def _cmd_show(args) -> int:
    from .io.log import summarise_log

    with _user_input():
        _existing_file(args.log)
        text = summarise_log(args.log)
    print(text)
    return 0


def _cmd_plot(args) -> int:
    from .io.log import read_log_bundle
    from .viz.plots import plot_log

    with _user_input():
        _existing_file(args.log)
        read_log_bundle(args.log)  # a damaged or foreign file is bad input, not a bug
        out = _folder(args.out)
        written = plot_log(args.log, out)
    for path in written:
        print(f"wrote {path}")
    return 0


def _cmd_animate(args) -> int:
    from .viz.animate import animate_log

    with _user_input():
        _existing_file(args.log)
        path, frames = animate_log(args.log, args.out, fps=args.fps)
    print(f"wrote {path} ({frames} frames at {args.fps:g} fps)")
    return 0


def _cmd_batch(args) -> int:
    from .batch import run_batch

    with _batch_signals():
        try:
            with _user_input(), _options("workers", "address", "engine"):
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
            run = getattr(exc, "batch_run", None)
            kept = f"; {run.written} of {run.queries} rows kept in {run.results}, rerun to finish" if run else ""
            print(f"\n{PROG}: interrupted{_printable(kept)}", file=sys.stderr)
            return 130
    if not args.quiet:
        how = {"inprocess": "one query after the other", "threads": "a pool of threads"}.get(run.engine, "Ray tasks")
        retry = " (kept on a rerun; --retry-failed plans them again)" if run.failed else ""
        print(
            f"wrote {run.results}: {run.queries} queries, {run.failed} failed{retry}; ran {run.ran}, "
            f"{run.skipped} already done, with --engine {args.engine} ({how}) in {run.wall_time:.1f} s"
        )
    return 0


@contextmanager
def _batch_signals():
    """SIGINT, SIGTERM and SIGHUP during a batch (those not ignored at start): the first raises KeyboardInterrupt (the finished rows are
    kept, the plans running finish); every later one only cancels the plans still running, so that
    the shutdown is faster, and never raises again. A second KeyboardInterrupt used to break out of
    the wait for the worker threads, so the interpreter finalised while a worker was still inside
    the core; that worker then died taking the GIL back (pthread_exit's unwinding through
    pybind11's noexcept gil_scoped_acquire: "terminate called without an active exception").
    The handlers stay until run_batch has joined every worker."""
    import signal
    import threading

    from .batch.plan import cancel_running

    if threading.current_thread() is not threading.main_thread():  # only it may set handlers
        yield
        return
    received = []

    def stop(signum, frame):
        received.append(signum)
        if len(received) == 1:
            raise KeyboardInterrupt
        cancel_running()

    previous = {sig: signal.signal(sig, stop) for sig in _stop_signals() if signal.getsignal(sig) != signal.SIG_IGN}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _stop_signals() -> tuple:
    """The signals that stop a command as Ctrl-C does (SIGHUP only where the platform has it)."""
    import signal

    return tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))


@contextmanager
def _signals_as_ctrl_c():
    """SIGTERM and SIGHUP raise KeyboardInterrupt, as Ctrl-C does, while a command runs: the run that
    is interrupted logs itself, and the exit status is 130. A signal ignored when bezga started (as
    ``nohup`` leaves SIGHUP) stays ignored; only the main thread may set handlers."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {
        sig: signal.signal(sig, signal.default_int_handler)
        for sig in _stop_signals()
        if sig != signal.SIGINT and signal.getsignal(sig) == signal.SIG_DFL
    }
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


class _PrintableOutput:
    """Standard output with every line passed through ``_files.printable``: a robot name or a path
    holding terminal escapes is shown escaped, whichever command prints it."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        from .io.files import printable

        self._stream.write("\n".join(printable(line) for line in text.split("\n")))
        return len(text)

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _refuse_repeated_options(argv: list[str]) -> str | None:
    """The first option (``--name``) given twice in ``argv``, up to a ``--``; argparse silently keeps the last."""
    seen = set()
    for token in argv:
        if token == "--":
            break
        if token.startswith("--"):
            name = token.split("=", 1)[0]
            if name in seen:
                return name
            seen.add(name)
    return None


def _printable(text: str) -> str:
    from .io.files import printable

    return printable(text)


def _existing_file(path: str) -> None:
    from .io.files import open_input

    open_input(path).close()  # no such file, a folder, a FIFO (which would block), a device: refused here


# -- parser ---------------------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    from . import __version__
    from .io.config import SEED_GOAL, SEED_START

    parser = _Parser(
        prog=PROG,
        description="Point-to-point paths for 6-DOF arms: a genetic algorithm over "
        "Bézier control points (Nguyen & Nguyen's method).",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True, parser_class=_Parser)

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
    p.set_defaults(func=_cmd_paper)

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
        type=_toml_value,
        metavar="NAME",
        help='instead of the file\'s ga.objective: "paper" (the seed\'s fitness) or "executable"',
    )
    p.add_argument(
        "--order",
        type=_toml_value,
        nargs="+",
        metavar="N",
        help="instead of the file's orders: the Bézier orders to plan, each in [2, 10]",
    )
    p.add_argument("--seed", type=_toml_value, metavar="N", help="instead of the file's ga.seed")
    p.add_argument("--points", type=_toml_value, metavar="N", help="instead of the file's scenario.points")
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"a smoke test: population {QUICK_PLAN['ga.population']}, {QUICK_PLAN['ga.generations']} "
        f"generations, {QUICK_PLAN['scenario.points']} points (--points still wins)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no messages")
    p.set_defaults(func=_cmd_plan)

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
    p.set_defaults(func=_cmd_survey)

    p = sub.add_parser("show", help="print a log's summary", description="Print the summary of an MCAP log.")
    p.add_argument("log", metavar="LOG.mcap")
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser("plot", help="draw a log's figures", description="Draw the figures of an MCAP log.")
    p.add_argument("log", metavar="LOG.mcap")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.set_defaults(func=_cmd_plot)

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
    p.set_defaults(func=_cmd_animate)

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
    p.set_defaults(func=_cmd_batch)
    return parser


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    parser = _parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        repeated = _refuse_repeated_options(argv)
        if repeated:
            parser.error(f"option {repeated} given twice: give it once")
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    stdout = sys.stdout
    try:
        sys.stdout = _PrintableOutput(stdout)
        with _signals_as_ctrl_c():
            code = args.func(args)
        stdout.flush()  # a full disk behind stdout shows here, inside the handlers below
        return code
    except _UserError as exc:
        from .io.files import printable

        for line in exc.lines:
            print(f"{PROG}: error: {printable(line)}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `bezga show LOG | head`: the reader left; say nothing more
        _discard_stdout(stdout)
        return 141
    except OSError as exc:  # only printing happens outside _user_input: stdout on a full disk, ...
        _discard_stdout(stdout)
        print(f"{PROG}: error: cannot write to standard output: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        log_path = getattr(exc, "log_path", None)
        message = f"; the interrupted run's log is {log_path}" if log_path else ""
        print(f"\n{PROG}: interrupted{_printable(message)}", file=sys.stderr)
        return 130
    except Exception:  # noqa: BLE001 - a bug in bezga: the traceback, and where to send it
        import traceback

        traceback.print_exc()
        print(
            f"{PROG}: error: internal error (a bug in bezga {_version()}); please report it with the "
            "traceback above and the command",
            file=sys.stderr,
        )
        return 1
    finally:
        sys.stdout = stdout


def _discard_stdout(stdout) -> None:
    """Point stdout's descriptor at /dev/null, so that the interpreter's last flush has nowhere to fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, stdout.fileno())
    except (OSError, ValueError, AttributeError, io.UnsupportedOperation):  # a stdout without a descriptor (tests)
        return
    try:
        stdout.flush()  # what is left in the buffer goes to /dev/null
    except (OSError, ValueError):
        pass


def _version() -> str:
    try:
        from . import __version__

        return __version__
    except Exception:  # noqa: BLE001
        return "?"
