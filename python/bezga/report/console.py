"""The live progress bars on a terminal, shared by ``bezga plan``/``paper``/``survey`` and ``bezga batch``.

A bar only where a person watches: without a terminal (a pipe, a file, CI) a bar would come out
hard-wrapped and truncated, so callers print plain lines instead.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from rich.progress import Progress

__all__ = ["is_terminal", "progress_bar"]


def is_terminal(stream) -> bool:
    """Whether ``stream`` is a terminal; False for a stream without ``isatty`` or a closed one."""
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def progress_bar(first_column: str, stream, *, transient: bool = False) -> Progress:
    """A rich bar on ``stream``: ``first_column``, the bar, done/total, the task's ``info`` field, time."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    return Progress(
        TextColumn(first_column),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        console=Console(file=stream),
        transient=transient,
    )
