"""Reading a log back: the PlanResult bit-exact, with what produced it, and the trajectory when the log
has one. A log is checked whole before anything is built from it: a damaged one is a ValueError naming
the file and what is wrong, and a log opens no file it names."""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...obstacle_distance import shape_clearances
from ...result import PlanResult
from ...robot import Robot
from ...scenario import Box, GAConfig, Scenario, check_obstacle_count
from ..files import printable
from . import codec
from . import format as _format
from .format import CONFIG_MAX_BYTES, TRAJECTORY_ARRAYS, result_max_bytes
from .records import Records, read_records

_DAMAGE = (AttributeError, KeyError, TypeError, ValueError, IndexError, RecursionError, OverflowError)
"""What rebuilding values from a damaged log raises."""


@dataclass(frozen=True)
class LogBundle:
    """Everything a log holds: the result and what produced it."""

    result: PlanResult = field(repr=False)
    robot: Robot
    scenario: Scenario
    ga: GAConfig
    extra: dict
    run: str  # "complete" or "interrupted": the run, not the plan (the plan's status is result.status)
    version: str  # bezga version that wrote the log


def read_log(path) -> PlanResult:
    """The PlanResult written to ``path``, equal to the original (bit-exact floats, same dtypes and shapes)."""
    return read_log_bundle(path).result


def read_log_bundle(path) -> LogBundle:
    """The result together with the robot, scenario, GA settings, extra and status it was logged with."""
    path = Path(path)
    return bundle_of(path, read_records(path))


# A /scene message may hold a cell's meshes and point clouds: bounded generously, but bounded.
SCENE_MAX_BYTES = 2**31


def _obstacles(items, records: Records) -> tuple:
    """The logged obstacles: boxes as {min, max}; shapes as {kind, ...}, a mesh's triangles and a
    point cloud's points read back from /scene (entity cell_<i>)."""
    from ...obstacles import Cylinder, Mesh, PointCloud, Sphere

    out: list = []
    scene = None
    shape_index = 0
    for item in items:
        kind = item.get("kind") if isinstance(item, dict) else None
        if kind is None:
            out.append(Box(**item))
            continue
        if kind == "sphere":
            out.append(Sphere(center=item["center"], radius=item["radius"]))
        elif kind == "cylinder":
            out.append(Cylinder(radius=item["radius"], length=item["length"], pose=item["pose"]))
        elif kind in ("mesh", "point cloud"):
            if scene is None:
                scene = {e["id"]: e for e in records.decode("/scene", 0, SCENE_MAX_BYTES)["entities"]}
            entity = scene[f"cell_{shape_index}"]
            if kind == "mesh":
                triangles = entity["triangles"][0]
                vertices = np.array([[p["x"], p["y"], p["z"]] for p in triangles["points"]])
                indices = np.array(triangles["indices"], dtype=np.int32).reshape(-1, 3)
                out.append(Mesh.from_triangles(vertices, indices, item["path"]))
            else:
                points = np.array([[s["pose"]["position"][a] for a in "xyz"] for s in entity["spheres"]])
                out.append(PointCloud(points.reshape(-1, 3), item["radius"]))
        else:
            raise ValueError(f"unknown obstacle kind {kind!r}")
        shape_index += 1
    return tuple(out)


def bundle_of(path: Path, records: Records) -> LogBundle:
    """The LogBundle of records already read from ``path``."""
    for topic in ("/config", "/result"):
        if not records.messages.get(topic):
            raise ValueError(f"{path}: not a bezga log (no {topic} message)")
    config = records.decode("/config", 0, CONFIG_MAX_BYTES)
    with _malformed(path):
        scenario_table = dict(config["scenario"])
        boxes = scenario_table["obstacles"]
        check_obstacle_count(len(boxes), "scenario.obstacles")
        scenario_table["obstacles"] = _obstacles(boxes, records)
        scenario = Scenario(**scenario_table)
        ga = GAConfig(**config["ga"])
        seven = config.get("extra", {}).get("seven_joint") if isinstance(config.get("extra"), dict) else None
        # A seven-joint run logs its six-joint sub-arm's plan: the sub-arm is rebuilt from the seven-joint
        # arm's table (extra.seven_joint.arm), as it cannot be from its own.
        robot = (
            _logged_sub_arm(seven["arm"])
            if isinstance(seven, dict) and "arm" in seven
            else _logged_robot(config["robot"])
        )
    message = records.decode("/result", -1, result_max_bytes(scenario, ga))  # bounded by the settings just read
    with _malformed(path):
        # Older logs lack the later fields (segments, the status's figures): their defaults; a
        # missing field without a default makes PlanResult raise TypeError below.
        values = {
            name: codec.decode_field(message[name], name, kind)
            for name, kind in codec.result_fields()
            if name in message
        }
        if values.get("status") in ("complete", "interrupted"):  # a format-1 log: no plan status
            del values["status"]
        result = PlanResult(**values, scenario=scenario)
        _check_shapes(result)
    box_count = sum(isinstance(o, Box) for o in scenario.obstacles)
    if len(result.min_clearance) == box_count < len(scenario.obstacles):
        # Written before results held the other shapes' clearances: theirs, measured as the core does.
        shapes = [c for _, c in shape_clearances(result.path, scenario.obstacles)]
        result.min_clearance = np.concatenate([np.asarray(result.min_clearance, float), shapes])
    if len(result.min_clearance) != len(scenario.obstacles):
        raise ValueError(
            f"{path}: malformed bezga log: result.min_clearance has {len(result.min_clearance)} values "
            f"for {len(scenario.obstacles)} obstacles"
        )
    return LogBundle(
        result=result,
        robot=robot,
        scenario=scenario,
        ga=ga,
        extra=config.get("extra", {}),
        run=_logged_run(records.metadata.get("bezga", {}), message),
        version=config.get("bezga_version", "unknown"),
    )


def _logged_run(metadata: dict, message: dict) -> str:
    """ "complete" or "interrupted"; a format-1 log called it ``status``."""
    if metadata.get("format", "1") == "1":
        return metadata.get("status") or message.get("status", "complete")
    return metadata.get("run") or message.get("run", "complete")


@contextmanager
def _malformed(path: Path) -> Iterator[None]:
    """What a damaged log raises while being rebuilt, as one ValueError naming the file."""
    try:
        yield
    except _DAMAGE as exc:
        raise ValueError(f"{path}: malformed bezga log: {type(exc).__name__}: {printable(exc)[:300]}") from None


def _logged_sub_arm(table) -> Robot:
    """The six-joint sub-arm of the seven-joint arm a log's ``extra.seven_joint.arm`` table describes."""
    from ...redundant_robot import _redundant_from_table

    if not isinstance(table, dict):
        raise ValueError(f"extra.seven_joint.arm: must be a table, got {type(table).__name__}")
    return _redundant_from_table(table).sub_arm()


def _logged_robot(table) -> Robot:
    """The robot of a log, rebuilt from the table the log holds and nothing else: a log is self-contained,
    so a table naming a file (``urdf``, ``opw`` as a YAML file, ``file``, ``preset``) is refused unopened."""
    if not isinstance(table, dict):
        raise ValueError(f"robot: must be a table, got {type(table).__name__}")
    named = [key for key in ("urdf", "file", "preset") if key in table]
    if isinstance(table.get("opw"), str):
        named.append("opw")
    if named:
        raise ValueError(
            f"robot.{named[0]}: names a file or preset; a log holds its robot as a full table "
            f"(D-H form) and bezga opens no file a log names"
        )
    return Robot.from_dict(table)


def _check_shapes(r: PlanResult) -> None:
    """The arrays of one result agree with each other (what the plots and the summary index by)."""
    n = len(r.path) if r.path.ndim >= 1 else 0
    if isinstance(r.segments, bool) or not isinstance(r.segments, int) or not 1 <= r.segments <= 256:
        raise ValueError(f"result.segments must be an integer between 1 and 256, got {r.segments!r}")
    control = (r.order + 1, 3) if r.segments == 1 else (r.segments, r.order + 1, 3)
    expected = {
        "path": (n, 3),
        "available": (n, 4),
        "available8": (n, 8),
        "route_configuration": (n,),
        "joint_angles": (n, 6),
        "near_obstacle": (n,),
        "control_points": control,
        "fitness_history": (len(r.fitness_history),),
        "mean_fitness_history": (len(r.fitness_history),),
    }
    for name, shape in expected.items():
        got = getattr(r, name).shape
        if got != shape:
            raise ValueError(f"result.{name} has shape {got}, expected {shape} (for {n} path points, order {r.order})")
    optional = {  # absent (older logs, or no orientation freedom) or one per point / control point
        "orientations": ((0, 3, 3), (n, 3, 3)),
        "freedom": ((0, 3), (n, 3)),
        "freedom_control_points": ((0, 3), (r.order + 1, 3)),
        "fraction": ((0,), (n,)),
        "fraction_control_points": ((0,), (r.order + 1,)),
    }
    for name, shapes in optional.items():
        got = getattr(r, name).shape
        if got not in shapes:
            raise ValueError(f"result.{name} has shape {got}, expected {' or '.join(map(str, shapes))}")
    if r.route.ndim != 2 or r.route.shape[1] != 3:
        raise ValueError(f"result.route has shape {r.route.shape}, expected (k, 3)")
    if r.min_clearance.ndim != 1:
        raise ValueError(f"result.min_clearance has shape {r.min_clearance.shape}, expected (obstacles,)")
    if not 1 <= r.order <= 10:
        raise ValueError(f"result.order must be between 1 and 10, got {r.order}")


def read_trajectory(path):
    """The bezga.Trajectory written to the log ``path`` (bit-exact), or None when the log has none."""
    from ...trajectory import Trajectory

    path = Path(path)
    records = read_records(path)
    if not records.messages.get("/trajectory"):
        return None
    message = records.decode("/trajectory", -1, _format.TRAJECTORY_MAX_BYTES)
    try:
        arrays = {name: codec.decode_array(message[name], name) for name in TRAJECTORY_ARRAYS}
        trajectory = Trajectory(
            **arrays,
            duration=codec.unreal(message["duration"]),
            rate=codec.unreal(message["rate"]),
            optimal_duration=codec.unreal(message["optimal_duration"]),
            max_velocity=np.array([codec.unreal(v) for v in message["max_velocity"]]),
            max_acceleration=np.array([codec.unreal(v) for v in message["max_acceleration"]]),
            max_tool_speed=codec.unreal(message["max_tool_speed"]),
            status=str(message.get("status", "")),
            reason=str(message.get("reason", "")),
        )
        _check_trajectory(trajectory)
        return trajectory
    except _DAMAGE as exc:
        raise ValueError(
            f"{path}: malformed /trajectory message: {type(exc).__name__}: {printable(exc)[:300]}"
        ) from None


def _check_trajectory(tr) -> None:
    """A trajectory read from a log is whole before anything draws it: one time axis of finite,
    non-decreasing samples from 0 to ``duration``, every array sized to it, finite positive limits."""
    t = tr.t
    if t.ndim != 1 or len(t) < 1:
        raise ValueError(f"t has shape {t.shape}, expected (samples,) with at least one sample")
    n = len(t)
    joints = tr.q.shape[1] if tr.q.ndim == 2 and tr.q.shape[1] == 7 else 6  # 7: a seven-joint arm's
    for name, shape in (
        ("q", (n, joints)),
        ("qd", (n, joints)),
        ("qdd", (n, joints)),
        ("tool_speed", (n,)),
        ("s", (n,)),
    ):
        if getattr(tr, name).shape != shape:
            raise ValueError(f"{name} has shape {getattr(tr, name).shape}, expected {shape} (for {n} samples of t)")
    for name in TRAJECTORY_ARRAYS:
        if not np.isfinite(getattr(tr, name)).all():
            raise ValueError(f"{name} holds a value that is not finite")
    if t[0] != 0 or (np.diff(t) < 0).any():
        raise ValueError("t must start at 0 and never decrease")
    if not (math.isfinite(tr.duration) and abs(tr.duration - t[-1]) <= 1e-9 * max(1.0, abs(t[-1]))):
        raise ValueError(f"duration {tr.duration!r} is not the last sample's time {t[-1]!r}")
    if not (math.isfinite(tr.rate) and tr.rate > 0):
        raise ValueError(f"rate must be a positive number (Hz), got {tr.rate!r}")
    for name in ("max_velocity", "max_acceleration"):
        limits = getattr(tr, name)
        if limits.shape != (joints,) or not (limits > 0).all():
            raise ValueError(f"{name} must be {joints} positive numbers (one per joint), got {limits.tolist()}")
    if not tr.max_tool_speed > 0:
        raise ValueError(f"max_tool_speed must be positive (or Infinity), got {tr.max_tool_speed!r}")
