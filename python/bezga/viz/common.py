"""What every figure shares: its colours, what it may call an answer (the status), its title's
wording, and how it is written (``save``: the Agg canvas, atomically)."""

from __future__ import annotations

import textwrap
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..result import PlanResult

DPI = 120
AVAILABLE_COLOUR = "#00b8d4"  # the paper's cyan
MISSING_COLOUR = "#e53935"  # the paper's red: no configuration, or too close to a box
CONFIGURATION_COLOURS = ("#1e88e5", "#fb8c00", "#43a047", "#8e24aa")
SERIES_COLOURS = ("#1e88e5", "#fb8c00", "#43a047", "#8e24aa", "#6d4c41", "#00897b", "#c0ca33", "#d81b60")
BOX_COLOUR = "#8d2a2a"
OBJECTIVE_STYLES = ((0, (5, 2)), "-")  # the first objective of a pair dashed, the second solid
OBJECTIVE_MARKERS = ("s", "o")  # and their control points as squares and dots


def status_note(result: PlanResult) -> str:
    """What a figure must say of ``result`` beside its path: "" for an executable result, else
    "infeasible: <reason>" or "not found: <reason>" (PlanResult.status and .reason).

    An infeasible result's path is not an answer (no path exists) and is not drawn; a not-found
    result's path is drawn, labelled "(drawn, not executable)".
    """
    if result.status == "executable":
        return ""
    word = "infeasible" if result.status == "infeasible" else "not found"
    return f"{word}: {result.reason}" if result.reason else word


def is_drawn(result: PlanResult) -> bool:
    return result.status != "infeasible"


def note_of_drawing(note: str, drawn: bool) -> str:
    if not note:
        return ""
    return note + (" (its path is not drawn)" if not drawn else " (drawn, not executable)")


def status_title(result) -> str:
    """ ", executable", ", infeasible: <reason>" or ", not found: <reason> (drawn, not executable)"."""
    note = status_note(result)
    if note:
        return f", {note}" + ("" if not is_drawn(result) else " (drawn, not executable)")
    return ", executable"


def short(objective: str) -> str:
    return objective.removesuffix(" objective")


def wrap(text: str, width: int) -> str:
    return "\n".join(textwrap.wrap(text, width, subsequent_indent="    ")) or text


def save(fig: Figure, out) -> Path:
    from ..io.files import write_atomic

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    # Through a fresh temporary file and a rename: a full disk leaves no truncated PNG under the
    # final name, and a symlink planted there is replaced, not written through.
    return write_atomic(out, lambda stream: fig.savefig(stream, dpi=DPI, format="png"))
