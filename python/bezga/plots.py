"""The seed paper's figures 3-15 as PNG files, from a survey, plan results, or a log alone.

Each function draws one figure, writes it to ``out`` and returns the path. Figures are built on
``matplotlib.figure.Figure`` and rendered by the Agg canvas without pyplot: nothing needs a display,
the caller's backend (a notebook's, say) is left alone, and no figure stays open afterwards.
"""

from __future__ import annotations

from itertools import cycle
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from .log import read_log_bundle
from .result import PlanResult
from .robot import CONFIGURATIONS
from .scenario import Box
from .survey import Survey, runs

DPI = 120
AVAILABLE_COLOUR = "#00b8d4"  # the paper's cyan
MISSING_COLOUR = "#e53935"  # the paper's red: no configuration, or too close to a box
CONFIGURATION_COLOURS = ("#1e88e5", "#fb8c00", "#43a047", "#8e24aa")
SERIES_COLOURS = ("#1e88e5", "#fb8c00", "#43a047", "#8e24aa", "#6d4c41", "#00897b", "#c0ca33", "#d81b60")
BOX_COLOUR = "#8d2a2a"


# -- the figures ---------------------------------------------------------------------------------


def plot_line_3d(survey: Survey, out, title: str = "End-effector along the straight line from A to B") -> Path:
    """Figure 3: the path in 3D from two viewpoints, cyan where some configuration exists, red where none."""
    points = np.asarray(survey.points, dtype=float)
    covered = np.asarray(survey.available, dtype=bool).any(axis=1)
    fig = Figure(figsize=(13, 6.2), layout="constrained")
    for column, (elevation, azimuth) in enumerate(((25, -60), (12, 30)), start=1):
        ax = fig.add_subplot(1, 2, column, projection="3d")
        ax.scatter(*points[covered].T, s=5, color=AVAILABLE_COLOUR, depthshade=False,
                   label=f"at least one configuration ({int(covered.sum())} points)")
        ax.scatter(*points[~covered].T, s=9, color=MISSING_COLOUR, depthshade=False,
                   label=f"no configuration ({int((~covered).sum())} points)")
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


def plot_path_3d(results: dict[str, PlanResult], out, obstacles=(), safe_distance: float = 0.05,
                 title: str = "End-effector paths (Bézier curves found by the GA)") -> Path:
    """Figures 6a-8a: the paths in 3D with control polygon and control points; boxes as wireframes."""
    boxes = _boxes(obstacles)
    fig = Figure(figsize=(9.5, 8), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    clouds = []
    for (label, result), colour in zip(results.items(), cycle(SERIES_COLOURS)):
        path, control = np.asarray(result.path, float), np.asarray(result.control_points, float).reshape(-1, 3)
        ax.plot(*path.T, color=colour, lw=2.2, label=f"{label}: path")
        ax.plot(*control.T, "--", color=colour, lw=1, alpha=0.8)
        ax.scatter(*control.T, s=36, color=colour, edgecolor="black", linewidth=0.6, depthshade=False,
                   label=f"{label}: control points and polygon")
        for j, p in enumerate(control[1:-1], start=1):
            ax.text(*p, f" P{j}", color=colour, fontsize=9)
        missing = ~np.asarray(result.available, bool).any(axis=1)
        if missing.any():
            ax.scatter(*path[missing].T, s=10, color=MISSING_COLOUR, depthshade=False,
                       label=f"{label}: no configuration ({int(missing.sum())} points)")
        clouds += [path, control]
    _draw_boxes(ax, boxes, safe_distance)
    if results:
        _mark_ends(ax, clouds[0])
    _frame_3d(ax, *clouds, *_box_corners(boxes, safe_distance))
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title)
    return _save(fig, out)


def plot_avoidance(before: PlanResult, after: PlanResult, box: Box, safe_distance: float, out,
                   title: str = "Obstacle avoidance", names: tuple[str, str] = ("(a) before", "(b) after")) -> Path:
    """Figures 9, 11, 13: the path before (a) and after (b) avoidance; the stretch within delta of the box in red."""
    fig = Figure(figsize=(14, 6.8), layout="constrained")
    clouds = [np.asarray(r.path, float) for r in (before, after)] + [np.asarray(r.control_points, float).reshape(-1, 3) for r in (before, after)]
    extent = (*clouds, *_box_corners([box], safe_distance))
    for column, (name, result) in enumerate(zip(names, (before, after)), start=1):
        ax = fig.add_subplot(1, 2, column, projection="3d")
        _draw_clearance(ax, result, [box], safe_distance)
        _frame_3d(ax, *extent)
        ax.set_title(f"{name}: order {result.order}")
        ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title)
    return _save(fig, out)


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
    """Figure 15, all six joints (docs/paper.md reading 11): each angle (left) and its change between neighbours (right).

    Gaps (NaN) break the lines. The change is the raw difference, so a 2π wrap of θ4 or θ6 shows as the jump
    that a controller would have to make.
    """
    fig = Figure(figsize=(14, 15))  # a fixed grid: the layout engine would double the drawing time of twelve axes
    # Room at the right for each Δθ panel's key (outside the curves) and at the bottom for the series.
    rows = -(-len(results) // 3)  # the series key: three per row
    fig.subplots_adjust(left=0.07, right=0.87, top=0.94, bottom=0.05 + 0.018 * rows, hspace=0.12, wspace=0.2)
    axes = fig.subplots(6, 2, sharex="col")
    for (label, result), colour in zip(results.items(), cycle(SERIES_COLOURS)):
        q = np.degrees(np.asarray(result.joint_angles, float))
        index = np.arange(1, len(q) + 1)
        dq = np.diff(q, axis=0)
        dq[np.abs(dq) < 1e-9] = 0.0  # rounding (1e-17°) is not motion: do not draw it as spikes
        for j in range(6):
            axes[j, 0].plot(index, q[:, j], color=colour, lw=1.4, label=label)
            axes[j, 1].plot(index[1:], dq[:, j], color=colour, lw=1.1, label=f"max {_max_abs(dq[:, j])}")
    for j in range(6):
        axes[j, 0].set_ylabel(f"θ{j + 1} (deg)")
        axes[j, 1].set_ylabel(f"Δθ{j + 1} (deg)")
        if results:  # each series' largest step, in its colour, beside the panel
            axes[j, 1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, title=f"|Δθ{j + 1}|",
                              title_fontsize=7, handlelength=1.2, borderaxespad=0.0)
        for ax in axes[j]:
            ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("point index along the path")
    axes[0, 0].set_title("joint angle")
    axes[0, 1].set_title("change between neighbouring points")
    if results:
        fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="lower center", ncols=min(len(results), 3), fontsize=9)
    fig.suptitle(title)
    return _save(fig, out)


def plot_log(log_path, out_dir) -> list[Path]:
    """Every figure a single log supports, drawn from the log alone (``bezga plot LOG.mcap --out DIR``)."""
    bundle = read_log_bundle(log_path)
    result, scenario = bundle.result, bundle.scenario
    out_dir = Path(out_dir)
    stem = Path(log_path).name.removesuffix(".mcap")
    run = f"order {result.order}" + (" (interrupted)" if bundle.status == "interrupted" else "")
    survey = Survey(points=result.path, available8=result.available8, available=result.available)
    written = [plot_line_3d(survey, out_dir / f"{stem}-line.png", f"{stem}: end-effector path, {run}")]
    if result.generations_run > 0:
        written.append(plot_fitness_and_availability(result, out_dir / f"{stem}-fitness-availability.png",
                                                     f"{stem}: fitness and available configurations, {run}"))
    else:
        written.append(plot_availability(result.available, out_dir / f"{stem}-availability.png",
                                         f"{stem}: arm configurations along the path, {run}"))
    written.append(plot_path_3d({run: result}, out_dir / f"{stem}-path.png", scenario.obstacles,
                                scenario.safe_distance, f"{stem}: path, control polygon and control points"))
    if scenario.obstacles:
        fig = Figure(figsize=(9.5, 8), layout="constrained")
        ax = fig.add_subplot(projection="3d")
        boxes = list(scenario.obstacles)
        _draw_clearance(ax, result, boxes, scenario.safe_distance)
        _frame_3d(ax, result.path, np.asarray(result.control_points, float).reshape(-1, 3), *_box_corners(boxes, scenario.safe_distance))
        ax.legend(loc="upper left", fontsize=8)
        ax.set_title(f"{stem}: the path near the obstacles, {run}")
        written.append(_save(fig, out_dir / f"{stem}-obstacles.png"))
    written.append(plot_joint_angles({run: result}, out_dir / f"{stem}-joints.png", f"{stem}: joint angles, {run}"))
    return written


# -- drawing pieces -------------------------------------------------------------------------------


def _draw_availability(ax, available) -> None:
    a = np.asarray(available)
    if a.ndim != 2 or a.shape[1] != 4:
        raise ValueError(f"available must have shape (n, 4), got {a.shape}")
    a = a.astype(bool)
    n = len(a)
    rows = [(f"C{k + 1} {CONFIGURATIONS[k]}: {int(a[:, k].sum())} points", a[:, k], CONFIGURATION_COLOURS[k]) for k in range(4)]
    missing = ~a.any(axis=1)
    rows.append((f"none: {int(missing.sum())} points", missing, MISSING_COLOUR))
    for row, (label, mask, colour) in enumerate(rows):
        spans = [(first - 0.5, last - first + 1) for first, last in runs(mask)]
        ax.broken_barh(spans, (len(rows) - 1 - row - 0.38, 0.76), facecolors=colour, label=label)
    ax.set_yticks([len(rows) - 1 - row for row in range(len(rows))], [f"C{k + 1}" for k in range(4)] + ["none"])
    ax.set_ylim(-0.6, len(rows) - 0.4)
    ax.set_xlim(0.5, max(n, 1) + 0.5)
    ax.set_xlabel(f"point index along the path (1 = A, {n} = B)")
    ax.set_ylabel("arm configuration")
    ax.grid(True, axis="x", alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
              title=f"available: {int(a.sum())} of {4 * n}", title_fontsize=8)


def _draw_fitness(ax, histories: dict[str, PlanResult]) -> None:
    for (label, result), colour in zip(histories.items(), cycle(SERIES_COLOURS)):
        best = np.asarray(result.fitness_history, float)
        mean = np.asarray(result.mean_fitness_history, float)
        state = ", interrupted" if result.interrupted else ""
        ax.plot(np.arange(1, len(best) + 1), best, "-", color=colour, lw=2,
                label=f"{label}: best {result.best_fitness:g} at generation {result.best_generation}{state}")
        ax.plot(np.arange(1, len(mean) + 1), mean, "--", color=colour, lw=1.2)
        if result.best_generation >= 1:
            ax.plot(result.best_generation, result.best_fitness, "o", ms=9, mfc="none", mec=colour, mew=2)
    key = [Line2D([], [], color="black", lw=2, label="best of the population (solid)"),
           Line2D([], [], color="black", lw=1.2, ls="--", label="population mean (dashed)"),
           Line2D([], [], color="black", marker="o", mfc="none", ls="", label="first generation at the final best")]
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
    ax.plot(*_keep(path, near).T, color=MISSING_COLOUR, lw=3.2,
            label=f"within δ = {safe_distance:g} m of a box ({int(near.sum())} points)")
    if near.any():  # a lone near point draws no segment; a dot keeps it visible
        ax.scatter(*path[near].T, s=6, color=MISSING_COLOUR, depthshade=False)
    control = np.asarray(result.control_points, float).reshape(-1, 3)
    ax.plot(*control.T, "--", color="0.45", lw=1)
    ax.scatter(*control.T, s=30, color="0.45", edgecolor="black", linewidth=0.5, depthshade=False, label="control points")
    _draw_boxes(ax, boxes, safe_distance)
    _mark_ends(ax, path)
    text = ", ".join(f"{c:.3f}" for c in clearance)
    ax.text2D(0.02, 0.02, f"min distance to box{'es' if len(boxes) > 1 else ''}: {text} m", transform=ax.transAxes, fontsize=9)


def _draw_boxes(ax, boxes, safe_distance: float) -> None:
    """Every box as one wireframe collection (and its inflation by ``safe_distance`` as another): one
    artist however many boxes, so that a scene of hundreds draws in about the time of one."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    if not boxes:
        return
    lows = [np.array(b.min, float) for b in boxes]
    highs = [np.array(b.max, float) for b in boxes]
    ax.add_collection3d(Line3DCollection([e for lo, hi in zip(lows, highs) for e in _box_edges(lo, hi)],
                                         colors=BOX_COLOUR, linewidths=1.6, label="obstacle"))
    if safe_distance > 0:
        inflated = [e for lo, hi in zip(lows, highs) for e in _box_edges(lo - safe_distance, hi + safe_distance)]
        ax.add_collection3d(Line3DCollection(inflated, colors=BOX_COLOUR, linewidths=0.8, linestyles=":",
                                             label=f"obstacle inflated by δ = {safe_distance:g} m"))


def _box_edges(lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    corners = np.array([[(lo, hi)[i][0], (lo, hi)[j][1], (lo, hi)[k][2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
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
    ax.set_zlabel("z (m)")


def _max_abs(values: np.ndarray) -> str:
    finite = np.abs(values[np.isfinite(values)])
    return f"{finite.max():.3g}°" if finite.size else "n/a"


def _save(fig: Figure, out) -> Path:
    from ._files import write_atomic

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    # Through a fresh temporary file and a rename: a full disk leaves no truncated PNG under the
    # final name, and a symlink planted there is replaced, not written through.
    return write_atomic(out, lambda stream: fig.savefig(stream, dpi=DPI, format="png"))
