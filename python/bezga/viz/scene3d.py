"""Pieces of the 3D figures: the obstacles as the planner saw them (boxes, spheres and cylinders as
wireframes, meshes as faces, point clouds as dots), the path near them, the ends A and B, equal axes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.ticker import MaxNLocator

from ..obstacle_distance import obstacle_distances
from ..obstacles import SHAPE_TYPES, Cylinder, Mesh, PointCloud, Sphere
from ..result import PlanResult
from ..scenario import Box, split_obstacles
from .common import AVAILABLE_COLOUR, BOX_COLOUR, MISSING_COLOUR, wrap

MAX_DRAWN_TRIANGLES = 3000
"""A mesh of more triangles is drawn decimated: every k-th triangle, so that a 10^5-triangle fixture
draws in about the time of a small one (its legend entry says how many are drawn)."""

MAX_DRAWN_POINTS = 4000
"""A point cloud of more points is drawn as an even subsample of this many (its legend entry says so)."""

_WIRE_STEPS = 24  # segments of a sphere's or a cylinder's circles


def draw_clearance(ax, result: PlanResult, obstacles, safe_distance: float) -> None:
    """The path, red where it comes within ``safe_distance`` of any obstacle (the boxes' closed form,
    the other shapes' exact distance from the core's cell), with the obstacles and control polygon."""
    path = np.asarray(result.path, float)
    obstacles = as_obstacles(obstacles)
    distance, names = obstacle_distances(path, obstacles)
    near: np.ndarray = np.asarray((distance <= safe_distance).any(axis=0)) if len(names) else np.zeros(len(path), bool)
    clearance = [float(np.nanmin(d)) if np.isfinite(d).any() else np.nan for d in distance]
    ax.plot(*_keep(path, ~near).T, color=AVAILABLE_COLOUR, lw=2.2, label=f"path (order {result.order})")
    only_boxes = all(isinstance(o, Box) for o in obstacles)
    ax.plot(
        *_keep(path, near).T,
        color=MISSING_COLOUR,
        lw=3.2,
        label=f"within δ = {safe_distance:g} m of {'a box' if only_boxes else 'an obstacle'} ({int(near.sum())} points)",
    )
    if near.any():  # a lone near point draws no segment; a dot keeps it visible
        ax.scatter(*path[near].T, s=6, color=MISSING_COLOUR, depthshade=False)
    control = np.asarray(result.control_points, float).reshape(-1, 3)
    ax.plot(*control.T, "--", color="0.45", lw=1)
    ax.scatter(
        *control.T, s=30, color="0.45", edgecolor="black", linewidth=0.5, depthshade=False, label="control points"
    )
    draw_obstacles(ax, obstacles, safe_distance)
    mark_ends(ax, path)
    if only_boxes:
        text = f"min distance to box{'es' if len(obstacles) > 1 else ''}: " + ", ".join(f"{c:.3f}" for c in clearance)
    else:
        text = "min distance: " + ", ".join(f"{c:.3f} ({name})" for c, name in zip(clearance, names))
    ax.text2D(0.02, 0.02, wrap(text + " m", 110), transform=ax.transAxes, fontsize=9)


def draw_no_path(ax, result: PlanResult, obstacles, safe_distance: float) -> None:
    """The panel of an infeasible result: the obstacles and the query's ends A and B, and no path."""
    draw_obstacles(ax, as_obstacles(obstacles), safe_distance)
    mark_ends(ax, result.path)
    ax.text2D(
        0.02, 0.02, "no path drawn: none exists (infeasible)", transform=ax.transAxes, fontsize=9, color=MISSING_COLOUR
    )


def draw_boxes(ax, boxes, safe_distance: float) -> None:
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


def box_corners(boxes, safe_distance: float) -> list[np.ndarray]:
    return [np.array([np.array(b.min) - safe_distance, np.array(b.max) + safe_distance]) for b in boxes]


def as_boxes(obstacles) -> list[Box]:
    """The boxes of ``obstacles`` (a Box, or a sequence of boxes and shapes)."""
    return [o for o in as_obstacles(obstacles) if isinstance(o, Box)]


def as_obstacles(obstacles) -> list:
    """``obstacles`` (one Box or shape, or a sequence) as a list, boxes first, then the shapes, in the
    order the core numbers them (scenario.as_obstacles); TypeError naming an item that is neither."""
    if isinstance(obstacles, (Box, *SHAPE_TYPES)):
        obstacles = [obstacles]
    boxes, shapes = split_obstacles(obstacles)
    return [*boxes, *shapes]


def draw_obstacles(ax, obstacles, safe_distance: float) -> None:
    """Every obstacle in the obstacle colour: the boxes (draw_boxes), spheres and cylinders as one
    wireframe collection, each mesh as its faces (decimated above MAX_DRAWN_TRIANGLES), each point cloud
    as a scatter (a subsample above MAX_DRAWN_POINTS)."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    items = as_obstacles(obstacles)
    boxes = [o for o in items if isinstance(o, Box)]
    draw_boxes(ax, boxes, safe_distance)
    labelled = bool(boxes)  # one legend entry "obstacle" for the wireframes

    def label(text: str) -> str:
        nonlocal labelled
        if labelled:
            return text if text != "obstacle" else "_nolegend_"
        labelled = True
        return text

    wires = [line for o in items if isinstance(o, (Sphere, Cylinder)) for line in _wireframe(o)]
    if wires:
        ax.add_collection3d(Line3DCollection(wires, colors=BOX_COLOUR, linewidths=1.0, label=label("obstacle")))
    for mesh in (o for o in items if isinstance(o, Mesh)):
        faces = decimated(mesh.vertices, mesh.triangles, MAX_DRAWN_TRIANGLES)
        total = len(mesh.triangles)
        name = Path(mesh.path).name  # as summary.md names it: the file, not its folders
        text = name if len(faces) == total else f"{name} (decimated: {len(faces):,} of {total:,} triangles)"
        ax.add_collection3d(
            Poly3DCollection(
                faces,
                facecolors=BOX_COLOUR,
                edgecolors="none",
                alpha=0.35,
                label=f"mesh: {text}",
            )
        )
    for cloud in (o for o in items if isinstance(o, PointCloud)):
        points = cloud.points
        step = max(1, -(-len(points) // MAX_DRAWN_POINTS))
        shown = points[::step]
        count = f"{len(shown):,} of {len(points):,} points drawn" if step > 1 else f"{len(points):,} points"
        ax.scatter(
            *shown.T, s=2, color=BOX_COLOUR, depthshade=False, label=f"point cloud, radius {cloud.radius:g} m ({count})"
        )


def decimated(vertices: np.ndarray, triangles: np.ndarray, limit: int) -> np.ndarray:
    """The mesh's faces (m, 3, 3) to draw, at most ``limit`` of them: all when it has no more, else the
    mesh decimated by vertex clustering (Rossignac and Borrel): vertices snapped to a grid, each cell's
    merged into their mean, the triangles that keep three distinct cells kept once. The grid is made
    coarser until few enough remain, so the surface stays whole (no stripes or holes of dropped faces)."""
    if len(triangles) <= limit:
        return vertices[triangles]
    lo = vertices.min(axis=0)
    extent = max(float((vertices.max(axis=0) - lo).max()), 1e-12)
    cells = 2.0 * np.sqrt(limit)  # a start near the answer for a surface
    while True:
        key = np.minimum(np.floor((vertices - lo) / extent * cells), cells - 1).astype(np.int64)
        _, cluster = np.unique(key, axis=0, return_inverse=True)
        cluster = cluster.reshape(-1)
        count = np.bincount(cluster).astype(float)
        centre = np.stack([np.bincount(cluster, weights=vertices[:, a]) for a in range(3)], axis=1) / count[:, None]
        merged = cluster[triangles]
        whole = (merged[:, 0] != merged[:, 1]) & (merged[:, 1] != merged[:, 2]) & (merged[:, 0] != merged[:, 2])
        merged = merged[whole]
        _, first = np.unique(np.sort(merged, axis=1), axis=0, return_index=True)
        merged = merged[np.sort(first)]
        if len(merged) <= limit or cells <= 2:
            return centre[merged[:limit]]
        cells *= 0.8


def _wireframe(shape) -> list[np.ndarray]:
    """A sphere as three great circles, a cylinder as its two end circles and four lines along it."""
    angle = np.linspace(0.0, 2 * np.pi, _WIRE_STEPS + 1)
    circle = np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=1)
    if isinstance(shape, Sphere):
        centre, r = np.asarray(shape.center), shape.radius
        return [centre + r * circle[:, order] for order in ([0, 1, 2], [0, 2, 1], [2, 0, 1])]
    pose = np.asarray(shape.pose)
    rotation, centre = pose[:3, :3], pose[:3, 3]
    half = 0.5 * shape.length
    ends = [centre + (shape.radius * circle + [0.0, 0.0, z]) @ rotation.T for z in (-half, half)]
    sides = [np.array([ends[0][k], ends[1][k]]) for k in range(0, _WIRE_STEPS, _WIRE_STEPS // 4)]
    return ends + sides


def obstacle_extent(obstacles, safe_distance: float) -> list[np.ndarray]:
    """Points that span every obstacle (boxes grown by ``safe_distance``), for frame_3d."""
    items = as_obstacles(obstacles)
    out = box_corners([o for o in items if isinstance(o, Box)], safe_distance)
    for o in items:
        if isinstance(o, (Sphere, Cylinder)):
            out.append(np.vstack(_wireframe(o)))
        elif isinstance(o, Mesh):
            out.append(np.array([o.vertices.min(axis=0), o.vertices.max(axis=0)]))
        elif isinstance(o, PointCloud):
            out.append(np.array([o.points.min(axis=0), o.points.max(axis=0)]))
    return out


def _keep(points: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The points with those outside ``mask`` set to NaN, so that one line call draws each run separately."""
    out = points.copy()
    out[~mask] = np.nan
    return out


def mark_ends(ax, points) -> None:
    finite = np.asarray(points, float)
    finite = finite[np.isfinite(finite).all(axis=1)]
    if len(finite) < 2:
        return
    for p, name, marker in ((finite[0], "A", "^"), (finite[-1], "B", "s")):
        ax.scatter(*p, s=70, marker=marker, color="black", depthshade=False, zorder=5)
        ax.text(*p, f"  {name}", fontsize=12, fontweight="bold")


def frame_3d(ax, *clouds) -> None:
    """Equal scale on x, y and z around everything drawn, so that curvature is not distorted."""
    pieces = [np.asarray(c, float).reshape(-1, 3) for c in clouds]
    pts = np.vstack(pieces) if pieces else np.empty((0, 3))
    pts = pts[np.asarray(np.isfinite(pts).all(axis=1))]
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


def control_polygon(result: PlanResult) -> np.ndarray:
    return np.asarray(result.control_points, float).reshape(-1, 3)
