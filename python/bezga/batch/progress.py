"""The batch's progress on stderr: done / failed / remaining, queries per second. A live bar (rich) in a
terminal; without one (a pipe, a file, CI) one plain line when the batch ends, not a bar drawn into a file."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from rich.progress import Progress

from ..report.console import is_terminal, progress_bar

__all__ = ["BatchProgress"]


class BatchProgress:
    """Counts the rows of one run; ``quiet`` keeps the counts and draws nothing."""

    def __init__(self, total: int, *, done: int = 0, failed: int = 0, quiet: bool = False):
        self.total, self.done, self.failed = total, done, failed
        self.ran = 0  # this run's rows, for the rate
        self.quiet = quiet
        self._bar: Progress | None = None
        self._t0 = time.perf_counter()

    def __enter__(self) -> BatchProgress:
        import sys

        self._t0 = time.perf_counter()
        if not self.quiet and is_terminal(sys.stderr):
            self._bar = progress_bar("batch", sys.stderr)
            self._bar.__enter__()
            self._task = self._bar.add_task("batch", total=self.total, completed=self.done, info=self._info())
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.update(self._task, info=self._info())
            self._bar.__exit__(*exc)
            self._bar = None
        elif not self.quiet:
            import sys

            print(f"batch: {self.done}/{self.total}, {self._info()}", file=sys.stderr, flush=True)

    def advance(self, row: dict) -> None:
        self.done += 1
        self.ran += 1
        self.failed += row.get("status") == "error"
        if self._bar is not None:
            self._bar.update(self._task, completed=self.done, info=self._info())

    @property
    def rate(self) -> float:
        elapsed = time.perf_counter() - self._t0
        return self.ran / elapsed if elapsed > 0 else 0.0

    def _info(self) -> str:
        return (
            f"done {self.done - self.failed}, failed {self.failed}, remaining {self.total - self.done}, "
            f"{self.rate:.1f} queries/s"
        )
