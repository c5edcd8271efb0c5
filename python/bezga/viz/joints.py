"""The joint angles along a path and their steps (Figures 15, 16a/b)."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import cycle
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..executable import ExecutableReport
from ..result import PlanResult
from . import common
from .common import (
    MISSING_COLOUR,
    OBJECTIVE_STYLES,
    SERIES_COLOURS,
    is_drawn,
    note_of_drawing,
    short,
    status_note,
    wrap,
)


def plot_joint_angles(results: dict[str, PlanResult], out, title: str = "Joint angles along the paths") -> Path:
    """Figure 15, all six joints (docs/paper.md reading 11): each angle along the route (left) and its
    step between neighbouring points (right).

    A line breaks at a gap and at a configuration switch: the step across either is not a motion of
    one configuration, and summary.md's smoothness table (section 4.4) leaves it out as well. Each
    Δθ panel's key gives the largest |Δθ| per path in rad, the table's quantity and unit
    (bezga.smoothness). A 2π wrap of θ4 or θ6 within one configuration still shows as the
    jump a controller would have to make. An infeasible result is not drawn; the note under the key says so.
    """
    series = [
        _JointSeries(label, colour, "-", _route_curves(result), status_note(result), drawn=is_drawn(result))
        for (label, result), colour in zip(results.items(), cycle(SERIES_COLOURS))
    ]
    fig = _joint_figure(
        series,
        title,
        [(s.label, s.colour) for s in series],
        (),
        ("a line breaks at a gap or a configuration switch", "on the same configuration"),
    )
    return common.save(fig, out)


def plot_branch_joint_angles(
    cases: dict[str, dict[str, tuple[PlanResult, ExecutableReport]]],
    out,
    title: str = "Joint angles along the best continuous IK branch",
) -> Path:
    """Figures 16a/b: the joint angles along each path's best IK branch (bezga.analyse_path), the
    paths of one case (``cases[label]``, e.g. the seed's and the executable objective's) in one
    colour, the first objective dashed, the second solid.

    Each value is a result and its analysis; a line ends where the branch breaks. Each Δθ panel's
    key gives the largest |Δθ| of each case per objective (rad, the analysis' ``largest_step_per_joint``,
    the executable table's quantity). An infeasible result is not drawn; the note under the key says so.
    """
    objectives = list(dict.fromkeys(name for paths in cases.values() for name in paths))
    styles = dict(zip(objectives, cycle(OBJECTIVE_STYLES)))
    series = [
        _JointSeries(
            label, colour, styles[objective], _branch_curves(report), status_note(result), objective, is_drawn(result)
        )
        for (label, paths), colour in zip(cases.items(), cycle(SERIES_COLOURS))
        for objective, (result, report) in paths.items()
    ]
    fig = _joint_figure(
        series,
        title,
        [(label, colour) for label, colour in zip(cases, cycle(SERIES_COLOURS))],
        [(objective, styles[objective]) for objective in objectives],
        ("a line ends where the branch breaks", "on the branch"),
    )
    return common.save(fig, out)


@dataclass(frozen=True)
class _JointCurves:
    """What a joint-angle figure draws of one path: the angles and the steps between neighbours."""

    angles: np.ndarray  # (n, 6) rad, NaN where there is none
    steps: np.ndarray  # (n - 1, 6) rad, from point i to i + 1; NaN where the line breaks
    breaks: np.ndarray  # (n - 1,) bool: no line between point i and i + 1
    largest: np.ndarray  # (6,) rad, the largest |step| per joint; NaN without one


@dataclass(frozen=True)
class _JointSeries:
    label: str  # the case: its colour
    colour: str
    style: object  # the objective: its line style
    curves: _JointCurves
    note: str  # status_note of the result: "" when it is drawn as an answer
    objective: str = ""
    drawn: bool = True  # False for an infeasible result: no path is its answer


def _route_curves(result: PlanResult) -> _JointCurves:
    """The route's joint angles, broken at every gap and configuration switch (bezga.smoothness' rule)."""
    from ..smoothness import smoothness  # the table's own numbers, so that the key cannot disagree with it

    angles = np.asarray(result.joint_angles, float)
    configuration = np.asarray(result.route_configuration).reshape(-1)
    same = (configuration[1:] == configuration[:-1]) & (configuration[1:] >= 0)
    steps = np.where(same[:, None], np.diff(angles, axis=0), np.nan)
    return _JointCurves(angles, steps, ~same, np.asarray(smoothness(result).max_step, float))


def _branch_curves(report: ExecutableReport) -> _JointCurves:
    """The best branch's joint angles (NaN outside its stretch), broken where the branch breaks."""
    angles = np.asarray(report.joint_angles, float)
    steps = np.diff(angles, axis=0)
    breaks = ~np.asarray(np.isfinite(steps).all(axis=1))
    steps[breaks] = np.nan
    largest = (
        np.asarray(report.largest_step_per_joint, float)
        if report.best_branch >= 0 and (~breaks).any()
        else np.full(6, np.nan)
    )
    return _JointCurves(angles, steps, breaks, largest)


def _broken(values: np.ndarray, breaks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x, values) with a NaN row between point i and i + 1 wherever ``breaks[i]``: one line call draws each piece."""
    at = np.flatnonzero(breaks) + 1
    return np.insert(np.arange(len(values), dtype=float), at, np.nan), np.insert(values, at, np.nan, axis=0)


def _joint_figure(series: list[_JointSeries], title: str, colour_key, style_key, rule: tuple[str, str]) -> Figure:
    """Six rows of θ (deg, left) and Δθ (rad, right) panels; a key of colours (cases) and styles
    (objectives) below, the notes of paths not drawn as answers under it, and beside each Δθ panel
    the largest step of each case. ``rule``: where a line breaks, and what a step is taken along."""
    notes = [
        wrap(f"{s.label}{', ' + s.objective if s.objective else ''}: {note_of_drawing(s.note, s.drawn)}", 150)
        for s in series
        if s.note
    ]
    key_rows = -(-(len(colour_key) + len(style_key)) // 6)
    note_rows = sum(n.count("\n") + 1 for n in notes)
    fig = Figure(figsize=(14, 15 + 0.22 * note_rows))  # a fixed grid: a layout engine would double the drawing time
    bottom = (0.55 + 0.3 * key_rows + 0.22 * note_rows) / fig.get_figheight()
    fig.subplots_adjust(left=0.07, right=0.85, top=0.94, bottom=bottom + 0.02, hspace=0.12, wspace=0.2)
    axes = fig.subplots(6, 2, sharex="col")
    for s in (s for s in series if s.drawn):
        for j in range(6):
            x, angle = _broken(np.degrees(s.curves.angles[:, j]), s.curves.breaks)
            axes[j, 0].plot(x, angle, color=s.colour, ls=s.style, lw=1.4)
            axes[j, 1].plot(
                np.arange(1, len(s.curves.steps) + 1),
                _no_rounding(s.curves.steps[:, j]),
                color=s.colour,
                ls=s.style,
                lw=1.1,
            )
    objectives = [name for name, _ in style_key]
    for j in range(6):
        axes[j, 0].set_ylabel(f"θ{j + 1} (deg)")
        axes[j, 1].set_ylabel(f"Δθ{j + 1} (rad)")
        if colour_key:
            _largest_step_key(axes[j, 1], j, series, colour_key, objectives)
        for ax in axes[j]:
            ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("point index along the path, 0-based (0 = A)")
    axes[0, 0].set_title(f"joint angle ({rule[0]})")
    axes[0, 1].set_title(f"step from the previous point {rule[1]}")
    handles = [Line2D([], [], color=colour, lw=2, label=label) for label, colour in colour_key]
    handles += [Line2D([], [], color="black", ls=style, lw=1.4, label=name) for name, style in style_key]
    if handles:
        fig.legend(
            handles=handles,
            loc="lower center",
            bbox_to_anchor=(0.5, (0.15 + 0.22 * note_rows) / fig.get_figheight()),
            ncols=min(len(handles), 6),
            fontsize=9,
        )
    if notes:
        fig.text(0.07, 0.12 / fig.get_figheight(), "\n".join(notes), fontsize=9, va="bottom", color=MISSING_COLOUR)
    fig.suptitle(title)
    return fig


def _largest_step_key(ax, joint: int, series: list[_JointSeries], colour_key, objectives: list[str]) -> None:
    """Beside a Δθ panel: the largest |Δθ| (rad) of each case, one value per objective."""
    handles = []
    for label, colour in colour_key:
        values = [_rad(s.curves.largest[joint]) if s.drawn else "–" for s in series if s.label == label]
        handles.append(Line2D([], [], color=colour, lw=2, label=" / ".join(values)))
    title = f"max |Δθ{joint + 1}| (rad)" + (
        "\n" + " / ".join(short(o) for o in objectives) if len(objectives) > 1 else ""
    )
    ax.legend(
        handles=handles,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=7,
        title=title,
        title_fontsize=7,
        handlelength=1.2,
        borderaxespad=0.0,
    )


def _no_rounding(steps: np.ndarray) -> np.ndarray:
    """Steps below 1e-11 rad (rounding, not motion) as 0: they would draw as spikes on an autoscaled axis."""
    return np.where(np.abs(steps) < 1e-11, 0.0, steps)


def _rad(value: float) -> str:
    """As summary.md's tables print radians."""
    return "–" if not np.isfinite(value) else f"{value:.4f}"
