"""Files: written so that a reader sees them whole or not at all (logs, results tables), and TOML read
with one set of messages for run files and robot files."""

from __future__ import annotations

import os
import secrets
import tomllib
from pathlib import Path
from typing import BinaryIO, Callable


class TomlFileError(ValueError):
    """A file that exists but is not a TOML table; the message is the reason, without the path."""


def read_toml(path: Path) -> dict:
    """The table in the TOML file ``path``. FileNotFoundError if there is none; TomlFileError if it is
    a folder, not UTF-8, not TOML or nested too deeply for the parser."""
    try:
        with path.open("rb") as f:
            return tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise TomlFileError(f"not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:  # tomllib decodes the whole file first
        raise TomlFileError(f"not valid TOML: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except RecursionError:  # tomllib parses nested arrays and inline tables recursively
        raise TomlFileError("not valid TOML: arrays or inline tables nested too deeply") from None
    except IsADirectoryError:
        raise TomlFileError("is a folder, not a TOML file") from None


def write_atomic(path, write: Callable[[BinaryIO], None]) -> Path:
    """Write ``path`` through ``write(stream)`` under a temporary name beside it, fsync it and rename it
    into place, then fsync the folder. An exception (Ctrl-C included) removes the temporary file and
    leaves whatever was at ``path`` untouched."""
    path = Path(path)
    tmp = path.with_name(f"{path.name}.{secrets.token_hex(4)}.tmp")
    try:
        with open(tmp, "xb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_folder(path.parent)
    return path


def fsync_folder(folder: Path) -> None:
    """Make a rename itself durable; not every platform can open a folder, and that is fine."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
