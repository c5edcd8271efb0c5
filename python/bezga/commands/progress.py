"""Progress on stderr while the runs of a command go."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from rich.progress import Progress

from ..report.console import is_terminal, progress_bar

__all__ = ["RunProgress"]


class RunProgress:
    """Progress on stderr while the runs go: live bars in a terminal, plain lines otherwise.

    In a terminal: one bar for the runs and one for the current run's generations, cleared when
    the runs are done (the results are printed once, on stdout, by the command). Without a
    terminal (a pipe, a file, CI) there are no bars, which would come out hard-wrapped and
    truncated: one plain line per finished run instead, "run 2 of 3 done: order 3 (1.2 s)".
    ``quiet`` silences both. Use as a context manager; ``run(label, generations)`` returns the
    callback to hand to ``Planner.plan``.
    """

    def __init__(self, runs: int, *, quiet: bool = False, stream=None):
        self.quiet = quiet
        self._total = runs
        self._done = 0
        self._bar: Progress | None = None
        self._stream = stream  # None: sys.stderr when the progress starts
        self._label = ""
        self._started = 0.0

    def __enter__(self) -> RunProgress:
        import sys

        if self._stream is None:
            self._stream = sys.stderr
        if not self.quiet and is_terminal(self._stream):
            self._bar = progress_bar("{task.description:<28}", self._stream, transient=True)
            self._bar.__enter__()
            self._runs = self._bar.add_task("runs", total=self._total, info="")
            self._gens = self._bar.add_task("generations", total=1, info="", visible=False)
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)
            self._bar = None

    def run(self, label: str, generations: int):
        self._label, self._started = label, time.perf_counter()
        bar = self._bar
        if bar is None:
            return None
        bar.reset(self._gens, total=generations, description=label, visible=True, info="")

        def progress(generation: int, best: float, mean: float) -> bool:
            bar.update(self._gens, completed=min(int(generation), generations), info=f"best {best:g}, mean {mean:.1f}")
            return True

        return progress

    def finish_run(self) -> None:
        self._done += 1
        if self._bar is not None:
            self._bar.advance(self._runs)
        elif not self.quiet:
            self._plain(
                f"run {self._done} of {self._total} done: {self._label} ({time.perf_counter() - self._started:.1f} s)"
            )

    def note(self, text: str) -> None:
        if self._bar is not None:
            self._bar.console.print(text, highlight=False, markup=False)
        elif not self.quiet:
            self._plain(text)

    def _plain(self, text: str) -> None:
        print(text, file=self._stream, flush=True)
