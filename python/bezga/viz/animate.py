"""The arm moving along a logged trajectory, as a GIF or MP4 without Foxglove: what ``bezga animate`` writes.

Top: the arm in 3D as sticks (the D-H chain: each link's frame origin, the end of its offset d along z,
the next origin; joints as dots) inside its geometry: a link with its own mesh (a URDF's collision mesh,
and the tool's mesh on link 6) as that mesh, decimated as the static figures decimate a mesh
(scene3d.decimated, at most MAX_LINK_TRIANGLES a link), any other link as the translucent capsules the
core checks (bezga.arm_geometry: each a cylinder with a sphere at either end); the obstacles
(scene3d.draw_obstacles: boxes, spheres, cylinders, meshes, point clouds) and the tool path, the part
already travelled drawn solid. Bottom: the six joint angles against time with a moving cursor.
Frames are evenly spaced in trajectory time at ``fps`` per second, so the video plays in real time:
``frame_count(duration, fps)`` of them. GIF through Pillow; MP4 through ffmpeg, refused when it is missing.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..arm_geometry import arm_capsules
from ..io.files import write_atomic_by_name
from ..io.log import read_log_bundle, read_trajectory
from .scene3d import decimated, draw_obstacles, obstacle_extent

__all__ = ["DEFAULT_FPS", "MAX_FPS", "MAX_LINK_TRIANGLES", "MIN_FPS", "animate_log", "frame_count", "link_faces"]

DEFAULT_FPS = 12
MAX_FRAMES = 2000
MIN_FPS, MAX_FPS = 0.01, 100.0
"""The frame rates a video may have: a GIF counts each frame's delay in hundredths of a second, so
100 fps is its finest step, and 0.01 fps (100 s a frame) stays far inside its 655.35 s at most."""
_JOINT_COLOURS = ("#1e88e5", "#fb8c00", "#43a047", "#8e24aa", "#6d4c41", "#00897b", "#e53935")
_ARM_COLOUR = "#f2bf33"
MAX_LINK_TRIANGLES = 600
"""A link's mesh (with the tool's on link 6) of more triangles is drawn decimated to this many, redrawn
at every frame."""


def frame_count(duration: float, fps: float) -> int:
    """Frames of a video of the trajectory: one every 1 / fps seconds from t = 0, the last at t = duration.
    ValueError when that is more than MAX_FRAMES (the product is compared before it becomes an integer,
    so that a huge duration is refused rather than overflowing)."""
    span = duration * fps
    if not span <= MAX_FRAMES:
        raise ValueError(f"--fps {fps:g}: {span:.4g} frames over {duration:.4g} s exceed {MAX_FRAMES}")
    return max(2, int(math.ceil(span - 1e-9)) + 1)


def check_fps(fps) -> float:
    """``fps`` as a float in [MIN_FPS, MAX_FPS]; ValueError naming --fps and the value otherwise."""
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not MIN_FPS <= fps <= MAX_FPS:
        raise ValueError(
            f"--fps must be a number from {MIN_FPS:g} to {MAX_FPS:g} frames per second "
            f"(a GIF's frame delay is counted in hundredths of a second), got {fps!r}"
        )
    return float(fps)


def _writer(out: Path, fps: float):
    from matplotlib import animation

    suffix = out.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)  # type: ignore[arg-type]  # a float rate works; the stub says int
    if suffix == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            raise ValueError(
                f"--out {out}: writing .mp4 needs ffmpeg, which is not installed here "
                f"(apt-get install ffmpeg), or write a .gif"
            )
        return animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])  # type: ignore[arg-type]
    raise ValueError(f"--out {out}: the video must be a .gif or an .mp4 file, got {suffix or 'no suffix'!r}")


def _capsule_surface(a: np.ndarray, b: np.ndarray, radius: float, sides: int = 8):
    """Mesh of a capsule a-b of this radius: a cylinder with hemispherical caps, as X, Y, Z grids."""
    axis = b - a
    length = float(np.linalg.norm(axis))
    w = axis / length if length > 0 else np.array([0.0, 0.0, 1.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(w, helper)
    u /= np.linalg.norm(u)
    v = np.cross(w, u)
    phi = np.linspace(0, 2 * np.pi, sides + 1)
    # Profile along the axis: the bottom cap, the cylinder, the top cap (polar angle from -pi/2 to pi/2).
    theta = np.linspace(-np.pi / 2, np.pi / 2, 7)
    along = np.concatenate([radius * np.sin(theta[:4]), length + radius * np.sin(theta[3:])])
    ring = np.concatenate([radius * np.cos(theta[:4]), radius * np.cos(theta[3:])])
    points = (
        a[None, None, :]
        + along[:, None, None] * w
        + ring[:, None, None] * (np.cos(phi)[None, :, None] * u + np.sin(phi)[None, :, None] * v)
    )
    return points[..., 0], points[..., 1], points[..., 2]


def link_faces(robot) -> list[np.ndarray | None]:
    """Each link's mesh faces (m, 3, 3) in its own D-H frame, decimated to at most MAX_LINK_TRIANGLES; link 6
    also carries the tool's mesh (moved from the flange frame). None for a link without a mesh."""
    flange = np.asarray(robot._core.flange)
    out: list[np.ndarray | None] = []
    for link, mesh in enumerate(robot.link_meshes):
        parts = [] if mesh is None else [(np.asarray(mesh[0], float), np.asarray(mesh[1]))]
        if link == 5 and robot.tool_mesh is not None:
            vertices, triangles = robot.tool_mesh
            parts.append((np.asarray(vertices, float) @ flange[:3, :3].T + flange[:3, 3], np.asarray(triangles)))
        limit = MAX_LINK_TRIANGLES // max(len(parts), 1)
        out.append(np.concatenate([decimated(v, t, limit) for v, t in parts]) if parts else None)
    return out


def _chain(frames: np.ndarray, d) -> np.ndarray:
    """The arm's polyline for frames (F, 7, 4, 4): o0, then per link the end of its offset d_i along
    z_{i-1} and the next origin o_i, (F, 13, 3)."""
    origins = frames[:, :, :3, 3]
    bends = origins[:, :-1] + np.asarray(d, float)[None, :, None] * frames[:, :-1, :3, 2]
    chain = np.empty((len(frames), 13, 3))
    chain[:, 0] = origins[:, 0]
    chain[:, 1::2] = bends
    chain[:, 2::2] = origins[:, 1:]
    return chain


def _sparse_ticks(ax) -> None:
    """At most four ticks per axis with short labels: at this figure size, matplotlib's default of
    about eight, printed as -0.25, -0.20, …, run into each other along x and y."""
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(nbins=4))
    ax.tick_params(labelsize=7, pad=0)


def _unsafe_note(trajectory) -> str:
    """The note of a video of a trajectory made for a path a controller must not run."""
    import textwrap

    status = "infeasible" if trajectory.status == "infeasible" else "not found"
    return "\n".join(
        textwrap.wrap(
            f"UNSAFE, for study only: the path is {status} ({trajectory.reason}); not a motion to execute", 95
        )
    )


def animate_log(log, out, *, fps: float = DEFAULT_FPS, dpi: int = 80) -> tuple[Path, int]:
    """Write the video of the trajectory in the log ``log`` to ``out`` (.gif or .mp4); returns (path, frames).

    ValueError when the log holds no trajectory (the path was not executable, or the log predates them),
    when ``fps`` is outside [MIN_FPS, MAX_FPS] or the video would exceed MAX_FRAMES frames, or for an
    unknown suffix. The video is written atomically (``write_atomic_by_name``): a symlink at ``out`` is
    replaced, never followed, and a failure leaves no partial file under ``out``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    log, out = Path(log), Path(out)
    fps = check_fps(fps)
    writer = _writer(out, fps)
    bundle = read_log_bundle(log)
    trajectory = read_trajectory(log)
    if trajectory is None:
        raise ValueError(
            f'{log}: the log holds no trajectory (only executable paths get one; plan with objective = "executable")'
        )
    frames_total = frame_count(trajectory.duration, fps)
    robot, scenario = bundle.robot, bundle.scenario
    times = np.minimum(np.arange(frames_total) / fps, trajectory.duration)
    index = np.searchsorted(trajectory.t, times - 1e-12).clip(0, len(trajectory.t) - 1)
    joints = trajectory.q
    if joints.shape[1] == 7:
        # A seven-joint log's robot is its six-joint sub-arm (read_log_bundle): joints 1-6 place every
        # link, and joint 7 turns the flange about its own axis only (the sub-arm's FK times that turn
        # is the seven-joint FK), so the sub-arm draws the arm and its tool point.
        joints = joints[:, :6]
    q = joints[index]
    frames = robot.frames(q)  # (F, 7, 4, 4)
    capsules = arm_capsules(robot, q)
    faces = link_faces(robot)  # the links with their own mesh are drawn as it, not as capsules
    own_mesh = [f is not None for f in faces]
    chain = _chain(frames, robot.d)  # (F, 13, 3)
    tool_path = robot.fk(joints)[:, :3, 3]

    # A fixed layout: constrained layout would be solved again for every frame.
    fig = Figure(figsize=(6.4, 6.6))
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(
        2,
        1,
        height_ratios=(3.2, 1),
        left=0.12,
        right=0.97,
        bottom=0.08,
        top=0.9 if trajectory.unsafe else 0.95,
        hspace=0.25,
    )  # room for the note
    ax = fig.add_subplot(grid[0], projection="3d")
    strip = fig.add_subplot(grid[1])
    # Fixed limits around everything the video shows, equal aspect.
    cloud = np.vstack(
        [chain.reshape(-1, 3), capsules.ends.reshape(-1, 3), tool_path]
        + [np.asarray(e, float).reshape(-1, 3) for e in obstacle_extent(scenario.obstacles, 0.0)]
    )
    centre = (cloud.max(axis=0) + cloud.min(axis=0)) / 2
    half = (cloud.max(axis=0) - cloud.min(axis=0)).max() / 2 + max(capsules.radius, default=0.0) + 0.02
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    _sparse_ticks(ax)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.view_init(elev=22, azim=-55)
    draw_obstacles(ax, scenario.obstacles, 0.0)  # boxes, spheres, cylinders, meshes, point clouds
    ax.plot(*tool_path.T, color="#00b8d4", lw=1.0, alpha=0.5)
    (travelled,) = ax.plot([], [], [], color="#00b8d4", lw=2.2)
    (sticks,) = ax.plot([], [], [], color="#333333", lw=2.5, marker="o", ms=4, mfc="#222222")
    title = ax.set_title("")
    if trajectory.unsafe:  # made with unsafe_ok=True: the video must not pass for an executable motion
        fig.text(0.5, 0.995, _unsafe_note(trajectory), ha="center", va="top", fontsize=7, color="#e53935")
    for j in range(trajectory.q.shape[1]):  # six joints, or seven
        strip.plot(trajectory.t, np.degrees(trajectory.q[:, j]), color=_JOINT_COLOURS[j], lw=1.2, label=f"θ{j + 1}")
    cursor = strip.axvline(0.0, color="black", lw=1.0)
    strip.set_xlim(0, max(trajectory.duration, 1e-9))
    strip.set_xlabel("t (s)")
    strip.set_ylabel("joint angle (°)")
    strip.legend(ncols=6, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 1.32), frameon=False)
    strip.grid(alpha=0.3)
    surfaces: list = []

    def draw(f: int):
        for s in surfaces:
            s.remove()
        surfaces.clear()
        for (a, b), radius, link in zip(capsules.ends[f], capsules.radius, capsules.link):
            if radius > 0 and not own_mesh[int(link)]:
                surfaces.append(
                    ax.plot_surface(
                        *_capsule_surface(a, b, radius), color=_ARM_COLOUR, alpha=0.35, linewidth=0, shade=True
                    )
                )
        for link, local in enumerate(faces):
            if local is not None:
                pose = frames[f, link + 1]
                world = local @ pose[:3, :3].T + pose[:3, 3]
                mesh = Poly3DCollection(world, facecolors=_ARM_COLOUR, edgecolors="#8a6d1f", linewidths=0.1, alpha=0.6)
                ax.add_collection3d(mesh)
                surfaces.append(mesh)
        sticks.set_data_3d(chain[f, :, 0], chain[f, :, 1], chain[f, :, 2])
        done = tool_path[: index[f] + 1]
        travelled.set_data_3d(done[:, 0], done[:, 1], done[:, 2])
        cursor.set_xdata([times[f], times[f]])
        title.set_text(
            f"{robot.name}, order {bundle.result.order}: t = {times[f]:.2f} s of {trajectory.duration:.2f} s"
        )
        return [sticks, travelled, cursor, title, *surfaces]

    def write(temporary: Path) -> None:
        with writer.saving(fig, str(temporary), dpi):  # one draw per frame (FuncAnimation draws each twice)
            for f in range(frames_total):
                draw(f)
                writer.grab_frame()

    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic_by_name(out, write)
    return out, frames_total


def save_frames(log, folder, frames=(0, -1), *, fps: float = DEFAULT_FPS) -> list[Path]:
    """PNG stills of chosen frames of the video (for a look without a player): what the tests and docs use."""
    from PIL import Image

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    gif, total = animate_log(log, folder / "animation.gif", fps=fps)
    paths = []
    with Image.open(gif) as image:
        for f in frames:
            image.seek(f % total)
            path = folder / f"frame{f % total:04d}.png"
            image.convert("RGB").save(path)
            paths.append(path)
    return paths
