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
in bezga. An option given twice is refused. Everything printed passes through ``bezga.io.files.printable``:
a name from a file never drives the terminal. This package only parses arguments
(``parser``), checks input (``errors``) and prints (``subcommands``); the work is in bezga.commands
(plan, survey), bezga.experiments.paper (the seed's experiments), bezga.batch and bezga.viz.
"""

from __future__ import annotations

import io
import os
import sys

from .errors import PROG, PrintableOutput, UserError, printable_text, refuse_repeated_options
from .parser import build_parser
from .signals import signals_as_ctrl_c

__all__ = ["main"]


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        repeated = refuse_repeated_options(argv)
        if repeated:
            parser.error(f"option {repeated} given twice: give it once")
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    stdout = sys.stdout
    try:
        sys.stdout = PrintableOutput(stdout)
        with signals_as_ctrl_c():
            code = args.func(args)
        stdout.flush()  # a full disk behind stdout shows here, inside the handlers below
        return code
    except UserError as exc:
        from ..io.files import printable

        for line in exc.lines:
            print(f"{PROG}: error: {printable(line)}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `bezga show LOG | head`: the reader left; say nothing more
        _discard_stdout(stdout)
        return 141
    except OSError as exc:  # only printing happens outside user_input: stdout on a full disk, ...
        _discard_stdout(stdout)
        print(f"{PROG}: error: cannot write to standard output: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        log_path = getattr(exc, "log_path", None)
        message = f"; the interrupted run's log is {log_path}" if log_path else ""
        print(f"\n{PROG}: interrupted{printable_text(message)}", file=sys.stderr)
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
        from .. import __version__

        return __version__
    except Exception:  # noqa: BLE001
        return "?"
