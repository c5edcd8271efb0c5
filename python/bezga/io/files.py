"""Files: every read and write of the package goes through here (docs/reliability.md).

- Inputs are opened with ``open_input``: a FIFO, a device or a folder is refused before anything
  waits on it, and the size can be bounded before a byte is read.
- Outputs are written with ``write_atomic``: a fresh unpredictable temporary name in the target's
  folder (``tempfile.mkstemp``: O_CREAT | O_EXCL | O_NOFOLLOW), fsync, an atomic rename. A symlink
  planted at the target is replaced, never written through; a full disk or Ctrl-C leaves the old
  file (or none) under the final name, never a truncated one.
- Appends (the batch journal) go through ``open_append``: O_NOFOLLOW, and only a regular file.
- Folders the package creates inside an output folder go through ``make_folder``: a symlink there
  is refused, so nothing is written outside the output.
"""

from __future__ import annotations

import io
import os
import re
import stat
import tempfile
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

import tomllib

__all__ = [
    "TOML_MAX_BYTES",
    "TOML_MAX_KEY_DEPTH",
    "InputFileError",
    "TomlFileError",
    "check_utf8_name",
    "copy_atomic",
    "fsync_folder",
    "make_folder",
    "open_append",
    "open_input",
    "printable",
    "read_input",
    "read_toml",
    "write_atomic",
    "write_atomic_by_name",
    "write_text",
]

_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_NONBLOCK = getattr(os, "O_NONBLOCK", 0)
_CLOEXEC = getattr(os, "O_CLOEXEC", 0)
_UMASK = os.umask(0o022)  # read once (os.umask can only be read by setting it) and put back at once
os.umask(_UMASK)


class InputFileError(ValueError):
    """An input that exists but cannot be read as a file: the message names the path and the reason."""


class TomlFileError(ValueError):
    """A file that exists but is not a TOML table; the message is the reason, without the path."""


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISSOCK, "a socket"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISLNK, "a symbolic link"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def printable(text) -> str:
    """``text`` with control characters (and other unprintable ones) escaped: a string from a file
    (a log's metadata, a table's cell) never drives the terminal it is printed on."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


def check_utf8_name(path, what: str = "file") -> None:
    """InputFileError when the name ``path`` holds bytes that are not UTF-8 (Python keeps them as lone
    surrogates): such a name cannot be written into a summary or a log, so it is refused before any work."""
    name = os.fspath(path)
    if isinstance(name, str):
        try:
            name.encode("utf-8")
        except UnicodeEncodeError:
            raise InputFileError(
                f"{printable(name)}: the {what} name holds bytes that are not UTF-8 text; rename it"
            ) from None


def open_input(path, *, max_bytes: int | None = None, what: str = "file") -> BinaryIO:
    """``path`` opened for reading, if it is a regular file (a symlink to one is fine) of at most
    ``max_bytes``. O_NONBLOCK on the open: a FIFO is refused instead of waiting for a writer.
    FileNotFoundError if there is nothing; InputFileError naming the path otherwise."""
    path = os.fspath(path)
    if "\0" in path:
        raise InputFileError(f"{path!r}: a path must not contain a NUL character")
    fd = os.open(path, os.O_RDONLY | _NONBLOCK | _CLOEXEC)
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise InputFileError(f"{path}: is {_kind(info.st_mode)}, not a {what}")
        if max_bytes is not None and info.st_size > max_bytes:
            raise InputFileError(f"{path}: {info.st_size:,} bytes, more than the {max_bytes:,} a {what} may have")
        if _NONBLOCK:
            import fcntl

            fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) & ~_NONBLOCK)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_input(path, *, max_bytes: int | None = None, what: str = "file") -> bytes:
    """The bytes of the regular file ``path`` (see ``open_input``)."""
    with open_input(path, max_bytes=max_bytes, what=what) as f:
        data = f.read() if max_bytes is None else f.read(max_bytes + 1)
    if max_bytes is not None and len(data) > max_bytes:  # it grew while being read
        raise InputFileError(f"{os.fspath(path)}: more than the {max_bytes:,} bytes a {what} may have")
    return data


TOML_MAX_BYTES = 2 * 2**20
"""The largest TOML file (run file, robot file) read: tomllib takes about a second a megabyte on a
loaded core, and a run file of MAX_OBSTACLES boxes is under 100 kB."""
TOML_MAX_KEY_DEPTH = 64
"""The most parts a TOML key may have (``a.b.c`` has three): tomllib's time grows with the square of it."""
_UTF8_BOM = b"\xef\xbb\xbf"


def read_toml(path: Path, *, max_key_depth: int = TOML_MAX_KEY_DEPTH) -> dict:
    """The table in the TOML file ``path``. FileNotFoundError if there is none; TomlFileError if it is
    a folder, a FIFO or another non-regular file, not UTF-8, not TOML, nested too deeply or holding a
    key of more than ``max_key_depth`` parts. A UTF-8 byte order mark (as Windows editors write) is
    skipped."""
    try:
        data = read_input(path, max_bytes=TOML_MAX_BYTES, what="TOML file")
    except InputFileError as exc:
        raise TomlFileError(str(exc).partition(": ")[2]) from None
    except IsADirectoryError:
        raise TomlFileError("is a folder, not a TOML file") from None
    data = data.removeprefix(_UTF8_BOM)
    _check_key_depth(data, max_key_depth)
    try:
        return tomllib.load(io.BytesIO(data))
    except tomllib.TOMLDecodeError as exc:
        raise TomlFileError(f"not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:  # tomllib decodes the whole file first
        raise TomlFileError(f"not valid TOML: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except RecursionError:  # tomllib parses nested arrays and inline tables recursively
        raise TomlFileError("not valid TOML: arrays or inline tables nested too deeply") from None


def _check_key_depth(data: bytes, max_depth: int) -> None:
    """Refuse a dotted key of more than ``max_depth`` parts before tomllib sees it: one linear regex
    search for that many parts joined by dots (bare or quoted), wherever they stand."""
    match = _deep_key(max_depth).search(data)
    if match:
        line = data.count(b"\n", 0, match.start()) + 1
        raise TomlFileError(
            f"line {line}: a dotted key of more than {max_depth} parts (at most {max_depth} are allowed)"
        )


def _deep_key(max_depth: int) -> re.Pattern[bytes]:
    # A bare part starts where a run of key characters starts, so that no run is rescanned from within.
    part = rb"""(?:(?<![A-Za-z0-9_-])[A-Za-z0-9_-]+|"[^"\n]*"|'[^'\n]*')"""
    return re.compile(part + rb"(?:[ \t]*\.[ \t]*" + part + rb"){%d}" % max_depth)


def write_atomic(path, write: Callable[[BinaryIO], object]) -> Path:
    """Write ``path`` through ``write(stream)`` under a fresh temporary name beside it (mkstemp:
    O_EXCL | O_NOFOLLOW, unpredictable), fsync it and rename it into place, then fsync the folder.
    An exception (Ctrl-C, a full disk included) removes the temporary file and leaves whatever was
    at ``path`` untouched. A symlink at ``path`` is replaced by the file, not followed; a folder
    there is an IsADirectoryError."""
    path = Path(path)
    with _replacing(path, ".tmp") as (fd, _), os.fdopen(fd, "wb") as stream:
        write(stream)
        stream.flush()
        os.fsync(stream.fileno())
    return path


def write_atomic_by_name(path, write: Callable[[Path], None]) -> Path:
    """``write_atomic`` for writers that take a file name rather than a stream (Pillow, ffmpeg):
    ``write(temporary)`` writes the fresh temporary file (made by mkstemp beside ``path``, with
    ``path``'s suffix so that the writer picks the same format), which is then checked to be still
    a regular file, fsynced and renamed into place. A symlink at ``path`` is replaced, never
    followed; on any failure the temporary file is removed and ``path`` is untouched."""
    path = Path(path)
    with _replacing(path, f".tmp{path.suffix}") as (fd, name):
        os.close(fd)
        write(Path(name))
        check = os.open(name, os.O_RDONLY | _NOFOLLOW | _CLOEXEC)  # not swapped for a link meanwhile
        try:
            if not stat.S_ISREG(os.fstat(check).st_mode):
                raise InputFileError(f"{path}: the temporary file beside it was replaced while being written")
            os.fsync(check)
        finally:
            os.close(check)
    return path


@contextmanager
def _replacing(path: Path, suffix: str):
    """A fresh temporary file beside ``path`` (mkstemp, with the mode open() would give it), as
    ``(fd, name)`` for the body to fill and fsync: renamed over ``path`` when the body returns and
    the folder fsynced; removed on any exception, an OSError about it named as ``path``."""
    if path.is_dir() and not path.is_symlink():
        raise IsADirectoryError(21, "Is a directory", str(path))
    try:
        fd, name = tempfile.mkstemp(prefix=f".{path.name[:60]}.", suffix=suffix, dir=path.parent)
    except OSError as exc:  # a read-only folder: the message names the file meant, not the temporary
        raise _naming(exc, path) from None
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # as open() would make it: mkstemp's 0600 is for the temporary name only
        yield fd, name
        os.replace(name, path)
    except BaseException as exc:
        try:
            os.unlink(name)
        except OSError:
            pass
        if isinstance(exc, OSError) and exc.filename in (None, name):  # a full disk: name the file meant
            raise _naming(exc, path) from None
        raise
    fsync_folder(path.parent)


def _naming(exc: OSError, path: Path) -> OSError:
    return type(exc)(exc.errno, exc.strerror or str(exc), str(path)) if exc.errno else exc


def write_text(path, text: str) -> Path:
    """``write_atomic`` for UTF-8 text."""
    data = text.encode("utf-8")
    return write_atomic(path, lambda stream: stream.write(data))


def copy_atomic(source, target, *, max_bytes: int = 16 * 2**20) -> Path:
    """Copy the regular file ``source`` to ``target`` with ``write_atomic``."""
    data = read_input(source, max_bytes=max_bytes)
    return write_atomic(target, lambda stream: stream.write(data))


def open_append(path) -> BinaryIO:
    """``path`` opened for appending (created if missing), refusing a symlink (O_NOFOLLOW) or
    anything but a regular file: an append never writes through a link planted in the folder."""
    path = os.fspath(path)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | _NOFOLLOW | _NONBLOCK | _CLOEXEC, 0o644)
    except OSError as exc:
        if os.path.islink(path):
            raise InputFileError(f"{path}: is a symbolic link; refusing to append through it") from None
        raise exc
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        raise InputFileError(f"{path}: is {_kind(info.st_mode)}; refusing to append to it")
    return os.fdopen(fd, "ab")


def make_folder(path) -> Path:
    """``path`` as a folder (created with its parents if missing). A symlink at ``path`` itself is
    refused: the package's own subfolders (``logs/``) are never links to somewhere else."""
    path = Path(path)
    if path.is_symlink():
        raise InputFileError(f"{path}: is a symbolic link; refusing to write through it")
    path.mkdir(parents=True, exist_ok=True)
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
