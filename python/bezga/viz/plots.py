"""The seed paper's figures 3-15 as PNG files, from a survey, plan results, or a log alone.

Each function draws one figure, writes it to ``out`` and returns the path. Figures are built on
``matplotlib.figure.Figure`` and rendered by the Agg canvas without pyplot: nothing needs a display,
the caller's backend (a notebook's, say) is left alone, and no figure stays open afterwards.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from itertools import cycle
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from ..executable import ExecutableReport
from ..io.log import read_log_bundle
from ..result import PlanResult
from ..robot import CONFIGURATIONS
from ..scenario import Box
from ..survey import Survey

DPI = 120
AVAILABLE_COLOUR = "#00b8d4"  # the paper's cyan
MISSING_COLOUR = "#e53935"  # the paper's red: no configuration, or too close to a box
CONFIGURATION_COLOURS = ("#1e88e5", "#fb8c00", "#43a047", "#8e24aa")
SERIES_COLOURS = ("#1e88e5", "#fb8c00", "#43a047", "#8e24aa", "#6d4c41", "#00897b", "#c0ca33", "#d81b60")
BOX_COLOUR = "#8d2a2a"
OBJECTIVE_STYLES = ((0, (5, 2)), "-")  # the first objective of a pair dashed, the second solid
OBJECTIVE_MARKERS = ("s", "o")  # and their control points as squares and dots


# -- what a figure may call an answer --------------------------------------------------------------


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


def _drawn(result: PlanResult) -> bool:
    return result.status != "infeasible"


def _note_of_drawing(note: str, drawn: bool) -> str:
    if not note:
        return ""
    return note + (" (its path is not drawn)" if not drawn else " (drawn, not executable)")


# -- the figures ---------------------------------------------------------------------------------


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
        _mark_ends(ax, points)
        ax.view_init(elev=elevation, azim=azimuth)
        ax.set_title(f"view: elevation {elevation}°, azimuth {azimuth}°")
        _frame_3d(ax, points)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=4)
    fig.suptitle(title)
    return _save(fig, out)


def plot_availability(available, out, title: str = "Arm configurations along the path") -> Path:
    """Figures 4, 6b-8b: one row per configuration C1..C4 across the point index, filled where available."""
    fig = Figure(figsize=(11, 4.4), layout="constrained")
    ax = fig.add_subplot()
    _draw_availability(ax, available)
    ax.set_title(title)
    return _save(fig, out)


def plot_fitness(histories: dict[str, PlanResult], out, title: str = "Fitness per generation") -> Path:
    """Figure 5: best (solid) and mean (dashed) fitness per generation for each run, best generation marked."""
    fig = Figure(figsize=(10, 5.5), layout="constrained")
    ax = fig.add_subplot()
    _draw_fitness(ax, histories)
    ax.set_title(title)
    return _save(fig, out)


def plot_path_3d(
    results: dict[str, PlanResult],
    out,
    obstacles=(),
    safe_distance: float = 0.05,
    title: str = "End-effector paths (Bézier curves found by the GA)",
) -> Path:
    """Figures 6a-8a: the paths in 3D with control polygon and control points; boxes as wireframes.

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
    box: Box,
    safe_distance: float,
    out,
    title: str = "Obstacle avoidance",
    names: tuple[str, str] = ("(a) before", "(b) after"),
) -> Path:
    """Figures 9, 11, 13: the path before (a) and after (b) avoidance; the stretch within delta of the box in red.

    Each panel's title gives its result's status where it has one; an infeasible result's panel
    draws the box and no path (status_note).
    """
    fig = Figure(figsize=(14, 6.8), layout="constrained")
    drawn = [r for r in (before, after) if _drawn(r)]
    extent = (
        [np.asarray(r.path, float) for r in drawn] + [_control(r) for r in drawn] + _box_corners([box], safe_distance)
    )
    for column, (name, result) in enumerate(zip(names, (before, after)), start=1):
        ax = fig.add_subplot(1, 2, column, projection="3d")
        if _drawn(result):
            _draw_clearance(ax, result, [box], safe_distance)
        else:
            _draw_no_path(ax, result, [box], safe_distance)
        _frame_3d(ax, *extent)
        heading = f"{name}: order {result.order}{_status_title(result)}"
        long = len(heading) > 140  # a reason that names every configuration: smaller, so the panel keeps its room
        ax.set_title(_wrap(heading, 110 if long else 70), fontsize=8 if long else 10)
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title)
    return _save(fig, out)


def _status_title(result) -> str:
    """ ", executable", ", infeasible: <reason>" or ", not found: <reason> (drawn, not executable)"."""
    note = status_note(result)
    if note:
        return f", {note}" + ("" if not _drawn(result) else " (drawn, not executable)")
    return ", executable"


def plot_fitness_and_availability(result: PlanResult, out, title: str = "Fitness and available configurations") -> Path:
    """Figures 10, 12, 14: fitness history (a, left) and availability along the path (b, right)."""
    fig = Figure(figsize=(16, 5), layout="constrained")
    left, right = fig.subplots(1, 2, width_ratios=(1, 1.4))
    _draw_fitness(left, {f"order {result.order}": result})
    left.set_title("(a) fitness per generation")
    _draw_availability(right, result.available)
    right.set_title("(b) arm configurations along the path")
    fig.suptitle(title)
    return _save(fig, out)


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
        _JointSeries(label, colour, "-", _route_curves(result), status_note(result), drawn=_drawn(result))
        for (label, result), colour in zip(results.items(), cycle(SERIES_COLOURS))
    ]
    fig = _joint_figure(
        series,
        title,
        [(s.label, s.colour) for s in series],
        (),
        ("a line breaks at a gap or a configuration switch", "on the same configuration"),
    )
    return _save(fig, out)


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
            label, colour, styles[objective], _branch_curves(report), status_note(result), objective, _drawn(result)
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
    return _save(fig, out)


def plot_log(log_path, out_dir) -> list[Path]:
    """Every figure a single log supports, drawn from the log alone (``bezga plot LOG.mcap --out DIR``).

    Every title carries the result's status; for an infeasible result the line and availability
    figures are titled as what they show, the straight line, and the others draw no path.
    """
    bundle = read_log_bundle(log_path)
    result, scenario = bundle.result, bundle.scenario
    out_dir = Path(out_dir)
    stem = Path(log_path).name.removesuffix(".mcap")
    source = f"log {Path(log_path).name}"  # the run is said once, from the result, not again from the file name
    run = f"order {result.order}" + (" (interrupted)" if result.interrupted else "") + _status_title(result)
    what = "end-effector path" if _drawn(result) else "the straight line A → B (no path is the answer)"
    survey = Survey(points=result.path, available8=result.available8, available=result.available)
    written = [plot_line_3d(survey, out_dir / f"{stem}-line.png", _wrap(f"{what}, {run} ({source})", 120))]
    if result.generations_run > 0:
        written.append(
            plot_fitness_and_availability(
                result,
                out_dir / f"{stem}-fitness-availability.png",
                _wrap(f"fitness and available configurations, {run} ({source})", 120),
            )
        )
    else:
        along = "the path" if _drawn(result) else "the straight line"
        written.append(
            plot_availability(
                result.available,
                out_dir / f"{stem}-availability.png",
                _wrap(f"arm configurations along {along}, {run} ({source})", 120),
            )
        )
    written.append(
        plot_path_3d(
            {f"order {result.order}": result},
            out_dir / f"{stem}-path.png",
            scenario.obstacles,
            scenario.safe_distance,
            f"path, control polygon and control points ({source})",
        )
    )
    if scenario.obstacles:
        fig = Figure(figsize=(9.5, 8), layout="constrained")
        ax = fig.add_subplot(projection="3d")
        boxes = list(scenario.obstacles)
        extent = _box_corners(boxes, scenario.safe_distance)
        if _drawn(result):
            _draw_clearance(ax, result, boxes, scenario.safe_distance)
            extent += [np.asarray(result.path, float), _control(result)]
        else:
            _draw_no_path(ax, result, boxes, scenario.safe_distance)
        _frame_3d(ax, *extent)
        ax.legend(loc="upper left", fontsize=8)
        ax.set_title(_wrap(f"the path near the obstacles, {run} ({source})", 90))
        written.append(_save(fig, out_dir / f"{stem}-obstacles.png"))
    written.append(
        plot_joint_angles(
            {f"order {result.order}": result},
            out_dir / f"{stem}-joints.png",
            _wrap(f"joint angles, {run} ({source})", 120),
        )
    )
    return written


# -- drawing pieces -------------------------------------------------------------------------------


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
    breaks = ~np.isfinite(steps).all(axis=1)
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
        _wrap(f"{s.label}{', ' + s.objective if s.objective else ''}: {_note_of_drawing(s.note, s.drawn)}", 150)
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
        "\n" + " / ".join(_short(o) for o in objectives) if len(objectives) > 1 else ""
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


def _short(objective: str) -> str:
    return objective.removesuffix(" objective")


def _no_rounding(steps: np.ndarray) -> np.ndarray:
    """Steps below 1e-11 rad (rounding, not motion) as 0: they would draw as spikes on an autoscaled axis."""
    return np.where(np.abs(steps) < 1e-11, 0.0, steps)


def _rad(value: float) -> str:
    """As summary.md's tables print radians."""
    return "–" if not np.isfinite(value) else f"{value:.4f}"


def _wrap(text: str, width: int) -> str:
    return "\n".join(textwrap.wrap(text, width, subsequent_indent="    ")) or text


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
        return _drawn(self.result)

    @property
    def name(self) -> str:
        return f"{self.label}, {_short(self.objective)}" if self.objective else self.label


def _line_width(style) -> float:
    return 2.4 if style == "-" else 1.8


def _missing_text(result: PlanResult) -> str:
    missing = int((~np.asarray(result.available, bool).any(axis=1)).sum())
    return f" ({missing} points with no configuration)" if missing else ""


def _path_figure(series: list[_PathSeries], key: list, out, obstacles, safe_distance: float, title: str) -> Path:
    boxes = _boxes(obstacles)
    fig = Figure(figsize=(9.5, 8.4), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    drawn = [s for s in series if s.drawn]
    clouds = [np.asarray(s.result.path, float) for s in drawn] + [_control(s.result) for s in drawn]
    clouds += _box_corners(boxes, safe_distance)
    # Paths often run together (a curve along the straight line): the widest line first, so that
    # each shows around the next.
    for s in sorted(drawn, key=lambda s: -s.width):
        path, control = np.asarray(s.result.path, float), _control(s.result)
        ax.plot(*path.T, color=s.colour, ls=s.style, lw=s.width)
        ax.plot(*control.T, ":", color=s.colour, lw=1, alpha=0.9)
        ax.scatter(
            *control.T, s=30, marker=s.marker, color=s.colour, edgecolor="black", linewidth=0.5, depthshade=False
        )
        missing = ~np.asarray(s.result.available, bool).any(axis=1)
        if missing.any():
            ax.scatter(*path[missing].T, s=10, color=MISSING_COLOUR, depthshade=False)
    _label_control_points(ax, drawn, clouds)
    _draw_boxes(ax, boxes, safe_distance)
    if drawn:
        _mark_ends(ax, clouds[0])
    _frame_3d(ax, *clouds)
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
    handles, _ = ax.get_legend_handles_labels()  # the boxes
    ax.legend(handles=key + handles, loc="upper left", fontsize=8)
    notes = [
        _wrap(
            f"{s.label}{', ' + s.objective if s.objective else ''}: {_note_of_drawing(status_note(s.result), s.drawn)}",
            110,
        )
        for s in series
        if status_note(s.result)
    ]
    if notes:
        ax.set_title("\n".join([title, *notes]), fontsize=10)
    else:
        ax.set_title(title)
    return _save(fig, out)


def _control(result: PlanResult) -> np.ndarray:
    return np.asarray(result.control_points, float).reshape(-1, 3)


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
    for position, text, owners in control_point_labels([(s.name, _control(s.result)) for s in drawn], 0.01 * extent):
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


def _draw_availability(ax, available) -> None:
    a = np.asarray(available)
    if a.ndim != 2 or a.shape[1] != 4:
        raise ValueError(f"available must have shape (n, 4), got {a.shape}")
    a = a.astype(bool)
    n = len(a)
    count = lambda k: f"{k} point" + ("" if k == 1 else "s")  # noqa: E731
    rows = [
        (f"C{k + 1} {CONFIGURATIONS[k]}: {count(int(a[:, k].sum()))}", a[:, k], CONFIGURATION_COLOURS[k])
        for k in range(4)
    ]
    missing = ~a.any(axis=1)
    rows.append((f"none: {count(int(missing.sum()))}", missing, MISSING_COLOUR))
    for row, (label, mask, colour) in enumerate(rows):
        spans = [(first - 0.5, length) for first, length in _spans(mask)]
        ax.broken_barh(spans, (len(rows) - 1 - row - 0.38, 0.76), facecolors=colour, label=label)
    ax.set_yticks([len(rows) - 1 - row for row in range(len(rows))], [f"C{k + 1}" for k in range(4)] + ["none"])
    ax.set_ylim(-0.6, len(rows) - 0.4)
    ax.set_xlim(-0.5, max(n, 1) - 0.5)
    ax.set_xlabel(f"point index along the path, 0-based (0 = A, {n - 1} = B)")
    ax.set_ylabel("arm configuration")
    ax.grid(True, axis="x", alpha=0.3)
    ax.legend(
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        fontsize=8,
        title=f"available: {int(a.sum())} of {4 * n}",
        title_fontsize=8,
    )


def _spans(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs of True in a 1-D mask as (first point, 0-based; length)."""
    edges = np.diff(np.concatenate(([0], np.asarray(mask, np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(a), int(b - a)) for a, b in zip(starts, ends)]


def _draw_fitness(ax, histories: dict[str, PlanResult]) -> None:
    for (label, result), colour in zip(histories.items(), cycle(SERIES_COLOURS)):
        best = np.asarray(result.fitness_history, float)
        mean = np.asarray(result.mean_fitness_history, float)
        state = ", interrupted" if result.interrupted else ""
        ax.plot(
            np.arange(1, len(best) + 1),
            best,
            "-",
            color=colour,
            lw=2,
            label=f"{label}: best {result.best_fitness:g} at generation {result.best_generation}{state}",
        )
        ax.plot(np.arange(1, len(mean) + 1), mean, "--", color=colour, lw=1.2)
        if result.best_generation >= 1:
            ax.plot(result.best_generation, result.best_fitness, "o", ms=9, mfc="none", mec=colour, mew=2)
    key = [
        Line2D([], [], color="black", lw=2, label="best of the population (solid)"),
        Line2D([], [], color="black", lw=1.2, ls="--", label="population mean (dashed)"),
        Line2D([], [], color="black", marker="o", mfc="none", ls="", label="first generation at the final best"),
    ]
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles + key, labels + [k.get_label() for k in key], loc="lower right", fontsize=8)
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness: Σ SAC_i / route points (eq. 7)")
    ax.grid(True, alpha=0.3)


def _draw_clearance(ax, result: PlanResult, boxes: list[Box], safe_distance: float) -> None:
    """The path, red where it comes within ``safe_distance`` of any box, with the boxes and control polygon."""
    path = np.asarray(result.path, float)
    near = np.zeros(len(path), bool)
    clearance = []
    for box in boxes:
        distance = distance_to_box(path, box)
        near |= distance <= safe_distance
        clearance.append(np.nanmin(distance) if np.isfinite(distance).any() else np.nan)
    ax.plot(*_keep(path, ~near).T, color=AVAILABLE_COLOUR, lw=2.2, label=f"path (order {result.order})")
    ax.plot(
        *_keep(path, near).T,
        color=MISSING_COLOUR,
        lw=3.2,
        label=f"within δ = {safe_distance:g} m of a box ({int(near.sum())} points)",
    )
    if near.any():  # a lone near point draws no segment; a dot keeps it visible
        ax.scatter(*path[near].T, s=6, color=MISSING_COLOUR, depthshade=False)
    control = np.asarray(result.control_points, float).reshape(-1, 3)
    ax.plot(*control.T, "--", color="0.45", lw=1)
    ax.scatter(
        *control.T, s=30, color="0.45", edgecolor="black", linewidth=0.5, depthshade=False, label="control points"
    )
    _draw_boxes(ax, boxes, safe_distance)
    _mark_ends(ax, path)
    text = ", ".join(f"{c:.3f}" for c in clearance)
    ax.text2D(
        0.02, 0.02, f"min distance to box{'es' if len(boxes) > 1 else ''}: {text} m", transform=ax.transAxes, fontsize=9
    )


def _draw_no_path(ax, result: PlanResult, boxes: list[Box], safe_distance: float) -> None:
    """The panel of an infeasible result: the boxes and the query's ends A and B, and no path."""
    _draw_boxes(ax, boxes, safe_distance)
    _mark_ends(ax, result.path)
    ax.text2D(
        0.02, 0.02, "no path drawn: none exists (infeasible)", transform=ax.transAxes, fontsize=9, color=MISSING_COLOUR
    )


def _draw_boxes(ax, boxes, safe_distance: float) -> None:
    """Every box as one wireframe collection (and its inflation by ``safe_distance`` as another): one
    artist however many boxes, so that a scene of hundreds draws in about the time of one."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    if not boxes:
        return
    lows = [np.array(b.min, float) for b in boxes]
    highs = [np.array(b.max, float) for b in boxes]
    ax.add_collection3d(
        Line3DCollection(
            [e for lo, hi in zip(lows, highs) for e in _box_edges(lo, hi)],
            colors=BOX_COLOUR,
            linewidths=1.6,
            label="obstacle",
        )
    )
    if safe_distance > 0:
        inflated = [e for lo, hi in zip(lows, highs) for e in _box_edges(lo - safe_distance, hi + safe_distance)]
        ax.add_collection3d(
            Line3DCollection(
                inflated,
                colors=BOX_COLOUR,
                linewidths=0.8,
                linestyles=":",
                label=f"obstacle inflated by δ = {safe_distance:g} m",
            )
        )


def _box_edges(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    corners = np.array(
        [[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)]
    )
    # corners are indexed by bits (x, y, z); an edge joins two corners that differ in one bit
    return [corners[[a, b]] for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]


def _box_corners(boxes, safe_distance: float) -> list[np.ndarray]:
    return [np.array([np.array(b.min) - safe_distance, np.array(b.max) + safe_distance]) for b in boxes]


def _boxes(obstacles) -> list[Box]:
    if isinstance(obstacles, Box):
        return [obstacles]
    boxes = list(obstacles)
    for i, box in enumerate(boxes):
        if not isinstance(box, Box):
            raise TypeError(f"obstacles[{i}] must be a bezga.Box, got {type(box).__name__}")
    return boxes


def distance_to_box(points, box: Box) -> np.ndarray:
    """Euclidean distance (m) of each point (n, 3) to an axis-aligned box; 0 inside, NaN for a NaN point."""
    p = np.asarray(points, float)
    lo, hi = np.array(box.min, float), np.array(box.max, float)
    return np.linalg.norm(np.maximum(np.maximum(lo - p, 0.0), p - hi), axis=1)


def _keep(points: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The points with those outside ``mask`` set to NaN, so that one line call draws each run separately."""
    out = points.copy()
    out[~mask] = np.nan
    return out


def _mark_ends(ax, points) -> None:
    finite = np.asarray(points, float)
    finite = finite[np.isfinite(finite).all(axis=1)]
    if len(finite) < 2:
        return
    for p, name, marker in ((finite[0], "A", "^"), (finite[-1], "B", "s")):
        ax.scatter(*p, s=70, marker=marker, color="black", depthshade=False, zorder=5)
        ax.text(*p, f"  {name}", fontsize=12, fontweight="bold")


def _frame_3d(ax, *clouds) -> None:
    """Equal scale on x, y and z around everything drawn, so that curvature is not distorted."""
    pts = [np.asarray(c, float).reshape(-1, 3) for c in clouds]
    pts = np.vstack(pts) if pts else np.empty((0, 3))
    pts = pts[np.isfinite(pts).all(axis=1)]
    if len(pts):
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre, half = (lo + hi) / 2.0, max(float((hi - lo).max()) / 2.0, 0.05) * 1.05
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] - half, centre[1] + half)
        ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=0.88)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):  # at most ~5 ticks: labels like -0.05 would run together
        axis.set_major_locator(MaxNLocator(nbins=5))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    # matplotlib turns the z label with the view, upside down from some azimuths (30° among them):
    # kept upright, reading bottom to top.
    ax.zaxis.set_rotate_label(False)
    ax.set_zlabel("z (m)", rotation=90)


def _save(fig: Figure, out) -> Path:
    from ..io.files import write_atomic

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    # Through a fresh temporary file and a rename: a full disk leaves no truncated PNG under the
    # final name, and a symlink planted there is replaced, not written through.
    return write_atomic(out, lambda stream: fig.savefig(stream, dpi=DPI, format="png"))
