"""Foxglove messages (the schemas pinned in ``schemas/``, copied verbatim from foxglove-sdk) as JSON
values: the planned scene (``SceneUpdate``), the arm's links fixed in their frames (``SceneUpdate``; six
joints or seven), the arm's frames along a trajectory (``FrameTransforms``) and its joints (``JointStates``)."""

from __future__ import annotations

import math

import numpy as np

from ...arm_geometry import capsules_in_link_frames, seven_joint_capsules_in_link_frames
from ...obstacles import SHAPE_TYPES, Cylinder, Mesh, PointCloud, Sphere
from ...result import PlanResult
from ...robot import Robot
from ...scenario import Scenario
from .format import ARM_FRAMES, FRAME, SEVEN_JOINT_ARM_FRAMES

_CYAN, _RED = (0.0, 0.8, 0.9, 1.0), (0.95, 0.1, 0.1, 1.0)
_GREY, _ORANGE = (0.6, 0.6, 0.6, 1.0), (1.0, 0.55, 0.0, 1.0)
# The control points' labels: a dark orange with a contrast ratio of about 4 against white (Foxglove's
# light theme) and about 5 against its near-black dark theme (tests/python/test_log.py); white was unreadable on light.
LABEL_COLOR = (0.85, 0.33, 0.0, 1.0)
_LINK_COLOUR = (0.95, 0.75, 0.2, 0.85)


def stamp(ns: int) -> dict:
    """A Foxglove timestamp from nanoseconds."""
    return dict(zip(("sec", "nsec"), divmod(int(ns), 10**9)))


def scene_update(result: PlanResult, scenario: Scenario, stamp_ns: int) -> dict:
    """``/scene``: the path as a line (cyan, red where no configuration exists), the control points as
    labelled spheres and their polygon, each box as a cube and its safe-distance inflation as a translucent cube."""
    when = stamp(stamp_ns)
    path = np.asarray(result.path, dtype=np.float64)
    finite = np.isfinite(path).all(axis=1)
    covered = np.asarray(np.asarray(result.available, dtype=bool).any(axis=1))
    if len(covered) != len(path):
        raise ValueError(f"result.available has {len(covered)} rows but result.path has {len(path)} points")
    entities = [
        _entity(
            "path",
            when,
            lines=[_line(path[finite], [_CYAN if ok else _RED for ok in covered[finite]], 3.0)],
            metadata={
                "total_available": result.total_available,
                "gaps": result.gaps,
                "switches": result.switches,
                "feasible": result.feasible,
            },
        )
    ]
    control = np.asarray(result.control_points, dtype=np.float64).reshape(-1, 3)  # a composite path's segments in a row
    control = control[np.isfinite(control).all(axis=1)]
    labels = ["A"] + [f"P{j}" for j in range(1, len(control) - 1)] + ["B"] if len(control) >= 2 else []
    entities.append(
        _entity(
            "control_points",
            when,
            spheres=[{"pose": _pose(p), "size": _xyz((0.02, 0.02, 0.02)), "color": _rgba(_ORANGE)} for p in control],
            lines=[_line(control, [], 1.5, color=_GREY)],
            texts=[
                {
                    "pose": _pose(p + (0.0, 0.0, 0.03)),
                    "billboard": True,
                    "font_size": 14.0,
                    "scale_invariant": True,
                    "color": _rgba(LABEL_COLOR),
                    "text": label,
                }
                for p, label in zip(control, labels)
            ],
        )
    )
    delta = scenario.safe_distance
    boxes = [b for b in scenario.obstacles if not isinstance(b, SHAPE_TYPES)]
    shapes = [s for s in scenario.obstacles if isinstance(s, SHAPE_TYPES)]
    entities += [cell_entity(shape, k, when) for k, shape in enumerate(shapes)]
    for i, box in enumerate(boxes, start=1):
        lo, hi = np.array(box.min), np.array(box.max)
        entities.append(_entity(f"obstacle_{i}", when, cubes=[_cube(lo, hi, (0.85, 0.2, 0.2, 0.8))]))
        entities.append(
            _entity(
                f"obstacle_{i}_safe_distance",
                when,
                cubes=[_cube(lo - delta, hi + delta, (1.0, 0.6, 0.2, 0.2))],
                metadata={"safe_distance_m": delta},
            )
        )
    return {"deletions": [], "entities": entities}


_CELL_COLOUR = (0.55, 0.35, 0.75, 0.85)


def cell_entity(shape, index: int, when: dict) -> dict:
    """``cell_<index>``: a shape beyond boxes as the planner saw it, in world coordinates: a sphere,
    a cylinder, a mesh as one triangle list (its vertices and indices), a point cloud as one sphere
    of its radius per point (``metadata``: kind, name, radius)."""
    colour = _rgba(_CELL_COLOUR)
    entity_id = f"cell_{index}"
    if isinstance(shape, Sphere):
        size = _xyz((2 * shape.radius,) * 3)
        return _entity(
            entity_id, when, {"kind": "sphere"}, spheres=[{"pose": _pose(shape.center), "size": size, "color": colour}]
        )
    if isinstance(shape, Cylinder):
        pose = np.asarray(shape.pose)
        cylinder = {
            "pose": {"position": _xyz(pose[:3, 3]), "orientation": _z_onto(pose[:3, 2])},
            "size": _xyz((2 * shape.radius, 2 * shape.radius, shape.length)),
            "bottom_scale": 1.0,
            "top_scale": 1.0,
            "color": colour,
        }
        return _entity(entity_id, when, {"kind": "cylinder"}, cylinders=[cylinder])
    if isinstance(shape, Mesh):
        core = shape._core_shape
        triangles = {
            "pose": _pose((0.0, 0.0, 0.0)),
            "points": [_xyz(v) for v in core.vertices],
            "color": colour,
            "colors": [],
            "indices": [int(i) for i in np.asarray(core.triangles).reshape(-1)],
        }
        return _entity(entity_id, when, {"kind": "mesh", "name": shape.path}, triangles=[triangles])
    if isinstance(shape, PointCloud):
        size = _xyz((max(2 * shape.radius, 0.005),) * 3)
        spheres = [{"pose": _pose(p), "size": size, "color": colour} for p in shape.points]
        metadata = {"kind": "point cloud", "radius_m": repr(shape.radius)}
        return _entity(entity_id, when, metadata, spheres=spheres)
    raise TypeError(f"not a cell shape: {type(shape).__name__}")


def _link_triangles(robot: Robot, link: int) -> list[dict]:
    """The link's own mesh (and on link 6 the tool's, carried from the flange frame) as one
    ``TriangleListPrimitive`` in the link's frame; none without a mesh."""
    parts = []
    mesh = robot.link_meshes[link]
    if mesh is not None:
        parts.append(mesh)
    if link == 5 and robot.tool_mesh is not None:
        flange = np.asarray(robot._core.flange)
        vertices, triangles = robot.tool_mesh
        parts.append((vertices @ flange[:3, :3].T + flange[:3, 3], triangles))
    primitives = []
    for vertices, triangles in parts:
        primitives.append(
            {
                "pose": _pose((0.0, 0.0, 0.0)),
                "points": [_xyz(p) for p in vertices],
                "color": _rgba(_LINK_COLOUR),
                "colors": [],
                "indices": [int(k) for k in np.asarray(triangles).ravel()],
            }
        )
    return primitives


def arm_links(robot: Robot, stamp_ns: int) -> dict:
    """``/arm/links``: one entity per link, ``link1`` .. ``link6``, fixed in its own frame ``link<i>``
    (frame_locked), so that it moves with ``/arm/transforms``: the link's own mesh as a triangle list
    when the robot has one (link 6 with the tool's), else its capsules as the core checks them (each
    a cylinder with a sphere at either end; a line where the radius is 0)."""
    meshes = [_link_triangles(robot, i) for i in range(6)]
    return _link_update(capsules_in_link_frames(robot), meshes, stamp(stamp_ns))


def seven_joint_arm_links(arm, stamp_ns: int) -> dict:
    """``/arm/links`` of a seven-joint arm (``bezga.RedundantRobot``): ``link1`` .. ``link7``, each fixed
    in its frame ``link<i>`` as ``arm_links`` draws a six-joint arm's. Links 1-6 are the sub-arm's (its
    own meshes when it has them, else its capsules); link 7, which the core does not check, is its
    D-H segments as a line (metadata ``clearance``: not checked)."""
    sub = arm.sub_arm()
    meshes = [_link_triangles(sub, i) for i in range(6)] + [[]]
    update = _link_update(seven_joint_capsules_in_link_frames(arm), meshes, stamp(stamp_ns))
    update["entities"][6]["metadata"].append({"key": "clearance", "value": "not checked (counted with the tool)"})
    return update


def _link_update(links: list, meshes: list[list[dict]], when: dict) -> dict:
    """One frame-locked entity ``link<i>`` per link: its triangle lists when it has any, else its pieces."""
    entities = []
    for i, (pieces, triangles) in enumerate(zip(links, meshes), start=1):
        if triangles:
            entity = _entity(
                f"link{i}",
                when,
                triangles=triangles,
                metadata={"geometry": "mesh", "pieces": len(pieces)},
            )
            entity["frame_id"] = f"link{i}"
            entity["frame_locked"] = True
            entities.append(entity)
            continue
        cylinders, spheres, lines = [], [], []
        for a, b, radius in pieces:
            if radius > 0:
                diameter = _xyz((2 * radius, 2 * radius, 2 * radius))
                spheres += [{"pose": _pose(p), "size": diameter, "color": _rgba(_LINK_COLOUR)} for p in (a, b)]
                length = float(np.linalg.norm(b - a))
                if length > 0:
                    cylinders.append(
                        {
                            "pose": {"position": _xyz((a + b) / 2), "orientation": _z_onto(b - a)},
                            "size": _xyz((2 * radius, 2 * radius, length)),
                            "bottom_scale": 1.0,
                            "top_scale": 1.0,
                            "color": _rgba(_LINK_COLOUR),
                        }
                    )
            else:
                lines.append(_line(np.array([a, b]), [], 4.0, color=_LINK_COLOUR))
        radius = max((piece.radius for piece in pieces), default=0.0)
        entity = _entity(
            f"link{i}",
            when,
            cylinders=cylinders,
            spheres=spheres,
            lines=lines,
            metadata={"radius_m": radius, "pieces": len(pieces)},
        )
        entity["frame_id"] = f"link{i}"
        entity["frame_locked"] = True
        entities.append(entity)
    return {"deletions": [], "entities": entities}


def frame_transforms(stamp_ns: int, frames: np.ndarray, tool: np.ndarray) -> dict:
    """``/arm/transforms`` of one configuration: the chain base -> link1 -> ... -> linkJ -> tool (J = 6,
    or 7 for a seven-joint arm), each transform the child's frame in its parent's (``frames`` the J + 1
    frames base, 1..J as ``Robot.frames`` or ``RedundantRobot.frames`` gives them, ``tool`` the fk pose)."""
    when = stamp(stamp_ns)
    names = ARM_FRAMES if len(frames) == 7 else SEVEN_JOINT_ARM_FRAMES
    poses = list(frames[1:]) + [tool]
    parents = [np.eye(4)] + list(frames[1:])
    return {
        "transforms": [
            _frame_transform(when, parent_id, child_id, np.linalg.solve(parent, pose))
            for parent_id, child_id, parent, pose in zip((FRAME,) + names[:-1], names, parents, poses)
        ]
    }


def joint_states(stamp_ns: int, position, velocity, acceleration) -> dict:
    """``/arm/joints`` of one sample: joint1 .. jointJ (J = 6, or 7 for a seven-joint arm) with position
    (rad), velocity (rad/s) and acceleration (rad/s²); ValueError for a value that is not finite."""
    return {
        "timestamp": stamp(stamp_ns),
        "joints": [
            {
                "name": name,
                "position": _finite(position[j]),
                "velocity": _finite(velocity[j]),
                "acceleration": _finite(acceleration[j]),
            }
            for j, name in enumerate(f"joint{k}" for k in range(1, len(position) + 1))
        ],
    }


def _finite(x) -> float:
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"trajectory holds a non-finite value {x}")
    return x


def _entity(entity_id: str, when: dict, metadata: dict | None = None, **primitives) -> dict:
    entity = {
        "timestamp": when,
        "frame_id": FRAME,
        "id": entity_id,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": False,
        "metadata": [{"key": k, "value": str(v)} for k, v in (metadata or {}).items()],
    }
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        entity[kind] = primitives.pop(kind, [])
    assert not primitives, primitives
    return entity


def _line(points: np.ndarray, colors, thickness: float, color=_CYAN) -> dict:
    return {
        "type": 0,
        "pose": _pose((0.0, 0.0, 0.0)),
        "thickness": thickness,
        "scale_invariant": True,  # LINE_STRIP, pixels
        "points": [_xyz(p) for p in points],
        "color": _rgba(color),
        "colors": [_rgba(c) for c in colors],
        "indices": [],
    }


def _cube(lo, hi, color) -> dict:
    return {"pose": _pose((lo + hi) / 2.0), "size": _xyz(hi - lo), "color": _rgba(color)}


def _pose(position) -> dict:
    return {"position": _xyz(position), "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}


def _xyz(p) -> dict:
    return {"x": float(p[0]), "y": float(p[1]), "z": float(p[2])}


def _rgba(c) -> dict:
    return dict(zip("rgba", map(float, c)))


def _frame_transform(when: dict, parent: str, child: str, pose: np.ndarray) -> dict:
    return {
        "timestamp": when,
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": _xyz(pose[:3, 3]),
        "rotation": _quaternion(pose[:3, :3]),
    }


def _quaternion(r: np.ndarray) -> dict:
    """A rotation matrix as a unit quaternion (Shepperd's method: the largest of w, x, y, z first)."""
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    candidates = (trace, r[0, 0], r[1, 1], r[2, 2])
    k = int(np.argmax(candidates))
    if k == 0:
        w = math.sqrt(max(0.0, 1.0 + trace)) / 2
        x, y, z = (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w)
    elif k == 1:
        x = math.sqrt(max(0.0, 1.0 + r[0, 0] - r[1, 1] - r[2, 2])) / 2
        w, y, z = (r[2, 1] - r[1, 2]) / (4 * x), (r[0, 1] + r[1, 0]) / (4 * x), (r[0, 2] + r[2, 0]) / (4 * x)
    elif k == 2:
        y = math.sqrt(max(0.0, 1.0 - r[0, 0] + r[1, 1] - r[2, 2])) / 2
        w, x, z = (r[0, 2] - r[2, 0]) / (4 * y), (r[0, 1] + r[1, 0]) / (4 * y), (r[1, 2] + r[2, 1]) / (4 * y)
    else:
        z = math.sqrt(max(0.0, 1.0 - r[0, 0] - r[1, 1] + r[2, 2])) / 2
        w, x, y = (r[1, 0] - r[0, 1]) / (4 * z), (r[0, 2] + r[2, 0]) / (4 * z), (r[1, 2] + r[2, 1]) / (4 * z)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    return {"x": float(x / norm), "y": float(y / norm), "z": float(z / norm), "w": float(w / norm)}


def _z_onto(direction: np.ndarray) -> dict:
    """The quaternion that turns the z axis onto ``direction`` (a cylinder's axis)."""
    z = np.array([0.0, 0.0, 1.0])
    d = direction / np.linalg.norm(direction)
    axis = np.cross(z, d)
    s, c = float(np.linalg.norm(axis)), float(z @ d)
    if s < 1e-12:
        return {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0} if c > 0 else {"x": 1.0, "y": 0.0, "z": 0.0, "w": 0.0}
    half = math.atan2(s, c) / 2
    axis = axis / s * math.sin(half)
    return {"x": float(axis[0]), "y": float(axis[1]), "z": float(axis[2]), "w": math.cos(half)}
