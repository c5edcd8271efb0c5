"""What the command line does with bad input: one ``bezga: error:`` line per problem, naming the
option, file, key or row; and what it prints passes through ``printable``."""

from __future__ import annotations

import argparse
import os
import sys
from contextlib import contextmanager
from pathlib import Path

PROG = "bezga"


class UserError(Exception):
    """Bad input: the lines to print after ``bezga: error:``."""

    def __init__(self, lines):
        self.lines = [line for line in lines if line.strip()] or ["invalid input"]
        super().__init__("\n".join(self.lines))


class Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's usage errors, prefixed as every other error
        self.print_usage(sys.stderr)
        self.exit(2, f"{PROG}: error: {message}\n")


@contextmanager
def user_input():
    """Turn the exceptions that bad input or the environment raise into a UserError; anything else
    is a bug and propagates (to main: exit 1, "please report"). Every command runs inside it, the
    work included: a planning error from input (a start out of reach), a read-only folder, a full
    disk or too little memory is the user's to fix, not a traceback."""
    from ..io.config import ConfigError

    try:
        yield
    except ConfigError as exc:
        raise UserError(str(exc).splitlines()) from None
    except BrokenPipeError:
        raise
    except FileNotFoundError as exc:
        raise UserError([f"no such file: {exc.filename}" if exc.filename else str(exc)]) from None
    except (ValueError, TypeError) as exc:  # bezga's documented errors for bad input
        raise UserError(str(exc).splitlines()) from None
    except OSError as exc:  # an output folder that is a file, no permission, a full disk, ...
        reason = exc.strerror or str(exc)
        raise UserError([f"{exc.filename}: {reason}" if exc.filename else reason]) from None
    except MemoryError:
        raise UserError(["not enough memory for this run (make it smaller: population, points, rows)"]) from None
    except RecursionError:
        raise UserError(["input nested too deeply"]) from None


@contextmanager
def options(*names: str):
    """Name the option in a dataclass's message: 'points must be at least 2' -> '--points: must be at least 2'."""
    try:
        yield
    except (ValueError, TypeError) as exc:
        message = str(exc)
        name = next((n for n in names if message.startswith(n + " ")), None)
        raise ValueError(f"--{name}: {message[len(name) + 1 :]}" if name else message) from None


def output_folder(path: str) -> Path:
    """The output folder, created if missing, refused unless writable (before any work)."""
    from ..io.files import check_utf8_name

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


class PrintableOutput:
    """Standard output with every line passed through ``_files.printable``: a robot name or a path
    holding terminal escapes is shown escaped, whichever command prints it."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        from ..io.files import printable

        self._stream.write("\n".join(printable(line) for line in text.split("\n")))
        return len(text)

    def __getattr__(self, name):
        return getattr(self._stream, name)


def refuse_repeated_options(argv: list[str]) -> str | None:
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


def printable_text(text: str) -> str:
    from ..io.files import printable

    return printable(text)


def existing_file(path: str) -> None:
    from ..io.files import open_input

    open_input(path).close()  # no such file, a folder, a FIFO (which would block), a device: refused here
