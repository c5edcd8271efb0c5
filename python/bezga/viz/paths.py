"""The end-effector paths in 3D (the seed paper's Figures 3, 6a-8a, 9, 11, 13 and 17a)."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import cycle
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..result import PlanResult
from ..survey import Survey
from . import common
from .common import (
    AVAILABLE_COLOUR,
    MISSING_COLOUR,
    OBJECTIVE_MARKERS,
    OBJECTIVE_STYLES,
    SERIES_COLOURS,
    is_drawn,
    note_of_drawing,
    short,
    status_note,
    status_title,
    wrap,
)
from .scene3d import (
    as_obstacles,
    control_polygon,
    draw_clearance,
    draw_no_path,
    draw_obstacles,
    frame_3d,
    mark_ends,
    obstacle_extent,
)


def plot_line_3d(survey: Survey, out, title: str = "End-effector along the straight line from A to B") -> Path:
    """Figure 3: the path in 3D from two viewpoints, cyan where some configuration exists, red where none."""
    points = np.asarray(survey.points, dtype=float)
    covered = np.asarray(survey.available, dtype=bool).any(axis=1)
    fig = Figure(figsize=(13, 6.2), layout="constrained")
    for column, (elevation, azimuth) in enumerate(((25, -60), (12, 30)), start=1):
        ax = fig.add_subplot(1, 2, column, projection="3d")
        ax.scatter(
            *points[covered].T,
            s=5,
            color=AVAILABLE_COLOUR,
            depthshade=False,
            label=f"at least one configuration ({int(covered.sum())} points)",
        )
        ax.scatter(
            *points[~covered].T,
            s=9,
            color=MISSING_COLOUR,
            depthshade=False,
            label=f"no configuration ({int((~covered).sum())} points)",
        )
        mark_ends(ax, points)
        ax.view_init(elev=elevation, azim=azimuth)
        ax.set_title(f"view: elevation {elevation}°, azimuth {azimuth}°")
        frame_3d(ax, points)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=4)
    fig.suptitle(title)
    return common.save(fig, out)


def plot_path_3d(
    results: dict[str, PlanResult],
    out,
    obstacles=(),
    safe_distance: float = 0.05,
    title: str = "End-effector paths (Bézier curves found by the GA)",
) -> Path:
    """Figures 6a-8a: the paths in 3D with control polygon and control points; the obstacles as
    scene3d.draw_obstacles draws them.

    Control points that coincide (the GA's genes at their bounds often do) get one label naming them
    all. An infeasible result's path is not drawn; the title says so.
    """
    # Each path a little thinner than the one before, so that a later path never hides an earlier one it runs along.
    series = [
        _PathSeries(label, colour, "-", result, width=max(3.6 - 0.5 * k, 1.2))
        for k, ((label, result), colour) in enumerate(zip(results.items(), cycle(SERIES_COLOURS)))
    ]
    key = [
        Line2D([], [], color=s.colour, lw=s.width, label=s.label + _missing_text(s.result)) for s in series if s.drawn
    ]
    return _path_figure(series, key, out, obstacles, safe_distance, title)


def plot_path_pairs(
    cases: dict[str, dict[str, PlanResult]],
    out,
    obstacles=(),
    safe_distance: float = 0.05,
    title: str = "Paths of two objectives",
) -> Path:
    """Figure 17a: the paths of each case (``cases[label]``, e.g. the seed's and the executable
    objective's) in one colour, the first objective dashed, the second solid; control points and
    boxes as plot_path_3d. An infeasible result's path is not drawn; the title says so."""
    objectives = list(dict.fromkeys(name for paths in cases.values() for name in paths))
    styles = dict(zip(objectives, cycle(OBJECTIVE_STYLES)))
    markers = dict(zip(objectives, cycle(OBJECTIVE_MARKERS)))
    series = [
        _PathSeries(label, colour, styles[objective], result, objective, markers[objective])
        for (label, paths), colour in zip(cases.items(), cycle(SERIES_COLOURS))
        for objective, result in paths.items()
    ]
    key = [Line2D([], [], color=colour, lw=2.2, label=label) for label, colour in zip(cases, cycle(SERIES_COLOURS))]
    key += [
        Line2D(
            [],
            [],
            color="black",
            ls=styles[o],
            lw=_line_width(styles[o]),
            marker=markers[o],
            mfc="0.6",
            label=f"{o} (its control points {'squares' if markers[o] == 's' else 'dots'})",
        )
        for o in objectives
    ]
    return _path_figure(series, key, out, obstacles, safe_distance, title)


def plot_avoidance(
    before: PlanResult,
    after: PlanResult,
    box,
    safe_distance: float,
    out,
    title: str = "Obstacle avoidance",
    names: tuple[str, str] = ("(a) before", "(b) after"),
) -> Path:
    """Figures 9, 11, 13: the path before (a) and after (b) avoidance; the stretch within delta of the box in red.
    ``box``: the obstacle (a Box, a shape) or a sequence of them.

    Each panel's title gives its result's status where it has one; an infeasible result's panel
    draws the box and no path (status_note).
    """
    fig = Figure(figsize=(14, 6.8), layout="constrained")
    drawn = [r for r in (before, after) if is_drawn(r)]
    extent = (
        [np.asarray(r.path, float) for r in drawn]
        + [control_polygon(r) for r in drawn]
        + obstacle_extent(box, safe_distance)
    )
    for column, (name, result) in enumerate(zip(names, (before, after)), start=1):
        ax = fig.add_subplot(1, 2, column, projection="3d")
        if is_drawn(result):
            draw_clearance(ax, result, box, safe_distance)
        else:
            draw_no_path(ax, result, box, safe_distance)
        frame_3d(ax, *extent)
        heading = f"{name}: order {result.order}{status_title(result)}"
        long = len(heading) > 140  # a reason that names every configuration: smaller, so the panel keeps its room
        ax.set_title(wrap(heading, 110 if long else 70), fontsize=8 if long else 10)
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title)
    return common.save(fig, out)


@dataclass(frozen=True)
class _PathSeries:
    label: str  # the case: its colour
    colour: str
    style: object  # the objective: its line style
    result: PlanResult
    objective: str = ""
    marker: str = "o"  # of its control points
    width: float = 0.0  # of its line; 0: by its style

    def __post_init__(self):
        if not self.width:
            object.__setattr__(self, "width", _line_width(self.style))

    @property
    def drawn(self) -> bool:
        return is_drawn(self.result)

    @property
    def name(self) -> str:
        return f"{self.label}, {short(self.objective)}" if self.objective else self.label


def _line_width(style) -> float:
    return 2.4 if style == "-" else 1.8


def _missing_text(result: PlanResult) -> str:
    missing = int((~np.asarray(result.available, bool).any(axis=1)).sum())
    return f" ({missing} points with no configuration)" if missing else ""


def _path_figure(series: list[_PathSeries], key: list, out, obstacles, safe_distance: float, title: str) -> Path:
    obstacles = as_obstacles(obstacles)
    fig = Figure(figsize=(9.5, 8.4), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    drawn = [s for s in series if s.drawn]
    clouds = [np.asarray(s.result.path, float) for s in drawn] + [control_polygon(s.result) for s in drawn]
    clouds += obstacle_extent(obstacles, safe_distance)
    # Paths often run together (a curve along the straight line): the widest line first, so that
    # each shows around the next.
    for s in sorted(drawn, key=lambda s: -s.width):
        path, control = np.asarray(s.result.path, float), control_polygon(s.result)
        ax.plot(*path.T, color=s.colour, ls=s.style, lw=s.width)
        ax.plot(*control.T, ":", color=s.colour, lw=1, alpha=0.9)
        ax.scatter(
            *control.T, s=30, marker=s.marker, color=s.colour, edgecolor="black", linewidth=0.5, depthshade=False
        )
        missing = ~np.asarray(s.result.available, bool).any(axis=1)
        if missing.any():
            ax.scatter(*path[missing].T, s=10, color=MISSING_COLOUR, depthshade=False)
    _label_control_points(ax, drawn, clouds)
    draw_obstacles(ax, obstacles, safe_distance)
    if drawn:
        mark_ends(ax, clouds[0])
    frame_3d(ax, *clouds)
    key = list(key) + [
        Line2D(
            [],
            [],
            color="0.4",
            ls=":",
            lw=1,
            marker="o",
            mec="black",
            mew=0.5,
            label="control polygon (dotted) and control points",
        )
    ]
    if any((~np.asarray(s.result.available, bool).any(axis=1)).any() for s in drawn):
        key.append(Line2D([], [], color=MISSING_COLOUR, ls="", marker="o", ms=4, label="point with no configuration"))
    handles, _ = ax.get_legend_handles_labels()  # the obstacles
    ax.legend(handles=key + handles, loc="upper left", fontsize=8)
    notes = [
        wrap(
            f"{s.label}{', ' + s.objective if s.objective else ''}: {note_of_drawing(status_note(s.result), s.drawn)}",
            110,
        )
        for s in series
        if status_note(s.result)
    ]
    if notes:
        ax.set_title("\n".join([title, *notes]), fontsize=10)
    else:
        ax.set_title(title)
    return common.save(fig, out)


def control_point_labels(
    series: list[tuple[str, np.ndarray]], tolerance: float
) -> list[tuple[np.ndarray, str, list[str]]]:
    """One label per place: the inner control points (P1 … P(k-1)) of each named polygon, those
    within ``tolerance`` (m) of each other gathered into one label: "P2, P3" for two of one polygon,
    "P2 (order 3) = P2, P3 (order 4)" where polygons meet (elsewhere the colour names the polygon).

    ``series`` holds (name, control points (k + 1, 3)). Returns (position, text, names of the
    polygons at that place), in the order first seen.
    """
    places: list[tuple[np.ndarray, dict[str, list[int]]]] = []
    for name, control in series:
        for j, p in enumerate(np.asarray(control, float).reshape(-1, 3)[1:-1], start=1):
            owners = next((o for position, o in places if np.linalg.norm(position - p) <= tolerance), None)
            if owners is None:
                owners = {}
                places.append((p, owners))
            owners.setdefault(name, []).append(j)
    return [
        (
            position,
            " = ".join(
                ", ".join(f"P{j}" for j in indices) + (f" ({name})" if len(owners) > 1 else "")
                for name, indices in owners.items()
            ),
            list(owners),
        )
        for position, owners in places
    ]


def _label_control_points(ax, drawn: list[_PathSeries], clouds) -> None:
    """Each place's label in its polygon's colour; where polygons of several paths meet, a black
    label and a ring in each one's colour around the marker that the last one drew on top."""
    pts = np.vstack([np.asarray(c, float).reshape(-1, 3) for c in clouds]) if clouds else np.empty((0, 3))
    pts = pts[np.isfinite(pts).all(axis=1)]
    extent = float((pts.max(axis=0) - pts.min(axis=0)).max()) if len(pts) else 1.0
    colours = {s.name: s.colour for s in drawn}
    for position, text, owners in control_point_labels(
        [(s.name, control_polygon(s.result)) for s in drawn], 0.01 * extent
    ):
        ax.text(*position, f"  {text}", color=colours[owners[0]] if len(owners) == 1 else "black", fontsize=8)
        for ring, name in enumerate(owners[:-1]):
            ax.scatter(
                *position,
                s=30 + 45 * (len(owners) - 1 - ring),
                facecolor="none",
                edgecolor=colours[name],
                linewidth=1.6,
                depthshade=False,
            )
