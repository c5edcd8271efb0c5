"""MCAP logs of planning runs: one file per run, JSON messages under schemas pinned in ``bezga/schemas``.

Channels, in the order they are written:

- ``/config`` (``bezga.Config``): robot table, scenario, GA settings, bezga version, the caller's ``extra``.
- ``/scene`` (``foxglove.SceneUpdate``, the official schema copied verbatim from foxglove-sdk): the path
  as a line (cyan, red where no configuration exists), control points as spheres, the control polygon,
  each box as a cube and its safe-distance inflation as a translucent cube. Foxglove's 3D panel shows it.
- ``/generation`` (``bezga.Generation``): one message per generation, best and mean fitness.
- ``/result`` (``bezga.Result``): every field of :class:`bezga.PlanResult`, arrays with dtype and shape, and
  the plan's ``status`` ("executable", "infeasible" or "not-found"), ``reason`` and ``warnings`` as the
  result gives them; ``run`` says whether the run completed ("complete") or was "interrupted".

With a trajectory (``write_log(..., trajectory=traj)``, bezga.Trajectory), the arm moves on the
trajectory's time axis: the trajectory starts at log time T0 (1 ms after ``/result``) and the
sample at trajectory time t is logged at T0 + t (nanoseconds; header timestamps equal log times):

- ``/trajectory`` (``bezga.Trajectory``, at T0): the samples t, q, qd, qdd, tool_speed, s (arrays as
  in ``/result``), the rate, durations and the limits used: what ``read_trajectory`` gives back exactly.
- ``/arm/links`` (``foxglove.SceneUpdate``, at T0): one entity per link, ``link1`` .. ``link6``, its
  capsule (capsules.hpp: each piece a cylinder with a sphere at either end, radius ``link_radii``;
  a line where the radius is 0) fixed in its own frame ``link<i>`` (frame_locked), so it moves
  with the transforms below.
- ``/arm/transforms`` (``foxglove.FrameTransforms``, one per sample; see below for long ones): the chain base -> link1 ->
  ... -> link6 -> tool, each transform the child's D-H frame in its parent's (Robot.frames:
  frame i = link<i>; tool = the fk pose, frame 6 for the presets). All pinned from foxglove-sdk.
- ``/arm/joints`` (``foxglove.JointStates``, one per sample): joint1 .. joint6 with position (rad),
  velocity (rad/s) and acceleration (rad/s²).

A log must fit its budget (``LOG_BUDGET_BYTES``). The arm channels take about
``ARM_BYTES_PER_SAMPLE`` per sample, so a trajectory too long for half the budget (over ~40,000
samples: minutes of motion at 250 Hz) has its arm drawn at every k-th sample (the last one always
included), while ``/trajectory`` still holds every sample; a trajectory whose samples alone would
not fit is refused with a ValueError before anything is written.

The metadata record ``bezga`` holds ``run`` ("complete" or "interrupted"), the plan's ``status`` and the log
format ("2"; format 1 logs said ``status`` for what is now ``run``, and are read as such).
JSON has no NaN: a NaN float is written as null and the infinities as "Infinity" / "-Infinity".
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import numbers
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, fields
from importlib import resources
from pathlib import Path

import numpy as np
from mcap.writer import Writer

from .. import _core
from ..result import PlanResult
from ..robot import BRANCHES, CONFIGURATIONS, Robot
from ..scenario import Box, GAConfig, Scenario, check_obstacle_count
from .files import printable as _escape
from .files import read_input, write_atomic

FORMAT = "2"
FRAME = "base"
CHANNELS: dict[str, str] = {  # topic -> schema name, in the order written
    "/config": "bezga.Config",
    "/scene": "foxglove.SceneUpdate",
    "/generation": "bezga.Generation",
    "/result": "bezga.Result",
}
LOG_BUDGET_BYTES = 256 * 2**20
"""The most a log may hold, file and decompressed records alike: the reader refuses more (a
decompression bomb) and the writer refuses a run whose log would not fit (``max_logged_points``)."""
LOG_BYTES_PER_POINT = 700
"""An upper estimate of a log's bytes per path point (the /result arrays and the /scene line, as JSON)."""
TRAJECTORY_BYTES_PER_SAMPLE = 600
"""An upper estimate of the /trajectory message's bytes per sample (21 floats as JSON text)."""
ARM_BYTES_PER_SAMPLE = 3400
"""An upper estimate of /arm/transforms and /arm/joints per sample (seven transforms, six joints; measured ~3.1 kB)."""
TRAJECTORY_CHANNELS: dict[str, str] = {  # topic -> schema name, written after CHANNELS when a log has a trajectory
    "/trajectory": "bezga.Trajectory",
    "/arm/links": "foxglove.SceneUpdate",
    "/arm/transforms": "foxglove.FrameTransforms",
    "/arm/joints": "foxglove.JointStates",
}
_MCAP_MAGIC = b"\x89MCAP0\r\n"
_TICK_NS = 1_000_000  # log_time is a counter from the time of writing, 1 ms per message: order, not timing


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


def schema_text(name: str) -> bytes:
    """The pinned JSON schema ``name`` (e.g. ``"foxglove.SceneUpdate"``), as shipped in the package."""
    return (resources.files(__package__) / "schemas" / f"{name}.json").read_bytes()


# -- writing ------------------------------------------------------------------------------------


def write_log(
    path,
    result: PlanResult,
    *,
    robot: Robot,
    scenario: Scenario,
    ga: GAConfig,
    extra: dict | None = None,
    trajectory=None,
) -> Path:
    """Write one planning run to the MCAP file ``path`` and return the path.

    The file appears whole or not at all: it is written under a temporary name in the same folder,
    fsynced and renamed over ``path``. An interrupted result is logged completely, marked interrupted.
    """
    # Encode everything before touching the disk, so that bad input leaves no file behind at all.
    data = encode_log(result, robot=robot, scenario=scenario, ga=ga, extra=extra, trajectory=trajectory)
    return write_atomic(Path(path), lambda stream: stream.write(data))


def max_logged_points() -> int:
    """The most path points a logged run may have: what fits in LOG_BUDGET_BYTES."""
    return (LOG_BUDGET_BYTES - 2**20) // LOG_BYTES_PER_POINT


def check_loggable(points: int, what: str = "scenario.points") -> None:
    """Refuse, before any planning, a run whose log could not be written or read back."""
    if points > max_logged_points():
        raise ValueError(
            f"{what}: {points:,} points would make a log of about {points * LOG_BYTES_PER_POINT / 1e6:,.0f} MB, "
            f"more than the {LOG_BUDGET_BYTES / 2**20:.0f} MiB a bezga log may hold; "
            f"at most {max_logged_points():,} points are logged"
        )


def encode_log(
    result: PlanResult, *, robot: Robot, scenario: Scenario, ga: GAConfig, extra: dict | None = None, trajectory=None
) -> bytes:
    """The bytes of the MCAP log ``write_log`` writes (what bezga batch sends back from a worker)."""
    for name, value, kind in (
        ("result", result, PlanResult),
        ("robot", robot, Robot),
        ("scenario", scenario, Scenario),
        ("ga", ga, GAConfig),
    ):
        if not isinstance(value, kind):
            raise TypeError(f"{name} must be a bezga.{kind.__name__}, got {type(value).__name__}")
    check_loggable(len(result.path), "result.path")
    payloads = _payloads(result, robot, scenario, ga, extra, start_ns=time.time_ns())
    channels = dict(CHANNELS)
    if trajectory is not None:
        payloads += _trajectory_payloads(trajectory, robot, start_ns=payloads[-1][1] + _TICK_NS)
        channels.update(TRAJECTORY_CHANNELS)
    metadata = {
        "run": _run(result),
        "status": result.status,
        "format": FORMAT,
        "bezga_version": _core.__version__,
        "robot": robot.name,
        "order": str(result.order),
    }
    stream = io.BytesIO()
    _write_mcap(stream, payloads, metadata, channels)
    return stream.getvalue()


def _payloads(result, robot, scenario, ga, extra, start_ns: int) -> list[tuple[str, int, bytes]]:
    """(topic, log_time, JSON bytes) in the order they go into the file."""
    stamp = lambda sequence: start_ns + sequence * _TICK_NS  # noqa: E731
    config = {
        "bezga_version": _core.__version__,
        "robot": robot.to_dict(),
        "scenario": asdict(scenario),
        "ga": asdict(ga),
        "configurations": list(CONFIGURATIONS),
        "branches": list(BRANCHES),
        "extra": _plain(extra if extra is not None else {}, "extra"),
    }
    if not isinstance(config["extra"], dict):
        raise TypeError(f"extra must be a dict, got {type(extra).__name__}")
    payloads = [("/config", _dumps(config)), ("/scene", _dumps(_scene_update(result, scenario, stamp(1))))]
    payloads += [
        ("/generation", _dumps({"generation": g + 1, "best": _real(best), "mean": _real(mean)}))
        for g, (best, mean) in enumerate(zip(result.fitness_history, result.mean_fitness_history))
    ]
    # The plan's own status, reason and warnings are PlanResult fields; "run" is the run's completeness.
    message = {"run": _run(result)}
    # The scenario travels in /config (the result's own, when it has one).
    message.update(
        {f.name: _encode_field(getattr(result, f.name), f.name) for f in fields(PlanResult) if f.name != "scenario"}
    )
    payloads.append(("/result", _dumps(message)))
    return [(topic, stamp(sequence), data) for sequence, (topic, data) in enumerate(payloads)]


def _run(result: PlanResult) -> str:
    return "interrupted" if result.interrupted else "complete"


def _write_mcap(
    stream, payloads: list[tuple[str, int, bytes]], metadata: dict[str, str], channels: dict[str, str] = CHANNELS
) -> None:
    writer = Writer(stream)
    writer.start(profile="", library=f"bezga {_core.__version__}")
    channel = {}
    for topic, schema_name in channels.items():
        schema_id = writer.register_schema(name=schema_name, encoding="jsonschema", data=schema_text(schema_name))
        channel[topic] = writer.register_channel(topic=topic, message_encoding="json", schema_id=schema_id)
    for sequence, (topic, stamp, data) in enumerate(payloads):
        writer.add_message(channel_id=channel[topic], log_time=stamp, publish_time=stamp, sequence=sequence, data=data)
    writer.add_metadata("bezga", metadata)
    writer.finish()


def _dumps(obj) -> bytes:
    # allow_nan=False: a NaN that slipped past the encoders is a bug here, not invalid JSON in a log.
    return json.dumps(obj, allow_nan=False, separators=(",", ":")).encode()


# -- values <-> JSON ------------------------------------------------------------------------------

_ARRAY_DTYPES = {"b": "bool", "i": "int64", "u": "int64", "f": "float64"}


def _real(x):
    """A float as JSON: itself (repr round-trips exactly), null for NaN, a string for an infinity."""
    x = float(x)
    if math.isnan(x):
        return None
    if math.isinf(x):
        return "Infinity" if x > 0 else "-Infinity"
    return x


def _unreal(value) -> float:
    if value is None:
        return math.nan
    if value in ("Infinity", "-Infinity"):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, null or an infinity, got {value!r}")
    return float(value)


def _encode_field(value, name: str):
    """One PlanResult field: arrays keep dtype and shape, scalars keep their kind (bool, int, float)."""
    if isinstance(value, np.ndarray):
        return _encode_array(value, name)
    if isinstance(value, str):
        return value
    if isinstance(value, tuple) and all(isinstance(v, str) for v in value):  # warnings
        return list(value)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return _real(value)
    raise TypeError(
        f"result.{name} cannot be logged: expected an array, string, strings, bool or number, "
        f"got {type(value).__name__}"
    )


def _encode_array(array: np.ndarray, name: str) -> dict:
    dtype = _ARRAY_DTYPES.get(array.dtype.kind)
    if dtype is None:
        raise TypeError(f"result.{name} must be a bool, integer or float array, got dtype {array.dtype}")
    if dtype == "float64":
        floats = array.astype(np.float64)
        values = floats.astype(object)  # Python floats, so that NaN and inf can be swapped for JSON stand-ins
        values[np.isnan(floats)] = None
        values[floats == np.inf] = "Infinity"
        values[floats == -np.inf] = "-Infinity"
    elif dtype == "int64":
        if array.dtype.kind == "u" and array.size and array.max() > np.iinfo(np.int64).max:
            raise ValueError(f"result.{name} holds integers beyond int64")
        values = array.astype(np.int64)
    else:
        values = array.astype(bool)
    return {"dtype": dtype, "shape": list(array.shape), "values": values.tolist()}


def _decode_field(value, name: str, annotation: str):
    if annotation == "tuple[str, ...]":
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise ValueError(f"{name}: expected a list of strings, got {value!r}")
        return tuple(value)
    if isinstance(value, dict):
        return _decode_array(value, name)
    if annotation == "str":  # a string field is never an infinity stand-in
        if not isinstance(value, str):
            raise ValueError(f"{name}: expected a string, got {value!r}")
        return value
    if isinstance(value, (bool, int)):
        return value
    return _unreal(value)


def _decode_array(obj: dict, name: str) -> np.ndarray:
    dtype, shape = obj["dtype"], tuple(int(n) for n in obj["shape"])
    flat = list(_flatten(obj["values"]))
    if dtype == "float64":
        array = np.array([_unreal(v) for v in flat], dtype=np.float64)
    elif dtype == "int64":
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in flat):
            raise ValueError(f"{name}: int64 array holds non-integers")
        array = np.array(flat, dtype=np.int64)
    elif dtype == "bool":
        if not all(isinstance(v, bool) for v in flat):
            raise ValueError(f"{name}: bool array holds non-booleans")
        array = np.array(flat, dtype=bool)
    else:
        raise ValueError(f"{name}: unknown dtype {dtype!r}")
    if array.size != math.prod(shape):
        raise ValueError(f"{name}: {array.size} values do not fill shape {shape}")
    return array.reshape(shape)


def _flatten(values):
    if isinstance(values, list):
        for v in values:
            yield from _flatten(v)
    else:
        yield values


def _plain(value, where: str):
    """``extra`` as plain JSON values: numpy scalars and arrays unwrapped, NaN as null."""
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                raise TypeError(f"{where}: keys must be strings, got {key!r}")
            out[key] = _plain(item, f"{where}.{key}")
        return out
    if isinstance(value, (list, tuple)):
        return [_plain(item, f"{where}[{i}]") for i, item in enumerate(value)]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist(), where)
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        x = float(value)
        return x if math.isfinite(x) else None
    raise TypeError(f"{where} cannot be written as JSON: {type(value).__name__}")


# -- the Foxglove scene ---------------------------------------------------------------------------

_CYAN, _RED = (0.0, 0.8, 0.9, 1.0), (0.95, 0.1, 0.1, 1.0)
_GREY, _ORANGE = (0.6, 0.6, 0.6, 1.0), (1.0, 0.55, 0.0, 1.0)
# The control points' labels: a dark orange with a contrast ratio of about 4 against white (Foxglove's
# light theme) and about 5 against its near-black dark theme (tests/python/test_log.py); white was unreadable on light.
LABEL_COLOR = (0.85, 0.33, 0.0, 1.0)


def _scene_update(result: PlanResult, scenario: Scenario, stamp_ns: int) -> dict:
    stamp = dict(zip(("sec", "nsec"), divmod(stamp_ns, 10**9)))
    path = np.asarray(result.path, dtype=np.float64)
    finite = np.isfinite(path).all(axis=1)
    covered = np.asarray(result.available, dtype=bool).any(axis=1)
    if len(covered) != len(path):
        raise ValueError(f"result.available has {len(covered)} rows but result.path has {len(path)} points")
    entities = [
        _entity(
            "path",
            stamp,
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
            stamp,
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
    for i, box in enumerate(scenario.obstacles, start=1):
        lo, hi = np.array(box.min), np.array(box.max)
        entities.append(_entity(f"obstacle_{i}", stamp, cubes=[_cube(lo, hi, (0.85, 0.2, 0.2, 0.8))]))
        entities.append(
            _entity(
                f"obstacle_{i}_safe_distance",
                stamp,
                cubes=[_cube(lo - delta, hi + delta, (1.0, 0.6, 0.2, 0.2))],
                metadata={"safe_distance_m": delta},
            )
        )
    return {"deletions": [], "entities": entities}


def _entity(entity_id: str, stamp: dict, metadata: dict | None = None, **primitives) -> dict:
    entity = {
        "timestamp": stamp,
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


# -- the arm on the trajectory's time axis (see the top of this file) ------------------------------

_LINK_COLOUR = (0.95, 0.75, 0.2, 0.85)
_TRAJECTORY_ARRAYS = ("t", "q", "qd", "qdd", "tool_speed", "s")
_JOINT_NAMES = tuple(f"joint{j}" for j in range(1, 7))
ARM_FRAMES = ("link1", "link2", "link3", "link4", "link5", "link6", "tool")
"""Child frames of ``/arm/transforms``, in chain order; the first one's parent is ``base``."""


def _trajectory_payloads(trajectory, robot: Robot, start_ns: int) -> list[tuple[str, int, bytes]]:
    from ..trajectory import Trajectory

    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory must be a bezga.Trajectory, got {type(trajectory).__name__}")
    samples = len(trajectory.t)
    if samples * TRAJECTORY_BYTES_PER_SAMPLE > LOG_BUDGET_BYTES // 2:
        raise ValueError(
            f"trajectory: {samples:,} samples ({trajectory.duration:g} s at {trajectory.rate:g} Hz) would make "
            f"a log of over {samples * TRAJECTORY_BYTES_PER_SAMPLE / 1e6:,.0f} MB, more than the "
            f"{LOG_BUDGET_BYTES / 2**20:.0f} MiB a bezga log may hold; log it at a lower rate"
        )
    stride = arm_stride(samples)
    logged = np.unique(np.append(np.arange(0, samples, stride), samples - 1))  # every stride-th sample and the last
    message = {
        name: _encode_array(np.asarray(getattr(trajectory, name), dtype=np.float64), f"trajectory.{name}")
        for name in _TRAJECTORY_ARRAYS
    }
    message.update(
        rate=_real(trajectory.rate),
        duration=_real(trajectory.duration),
        optimal_duration=_real(trajectory.optimal_duration),
        max_velocity=[_real(v) for v in trajectory.max_velocity],
        max_acceleration=[_real(v) for v in trajectory.max_acceleration],
        max_tool_speed=_real(trajectory.max_tool_speed),
        status=trajectory.status,
        reason=trajectory.reason,
        unsafe=trajectory.unsafe,
    )
    stamp = _stamp(start_ns)
    payloads = [
        ("/trajectory", start_ns, _dumps(message)),
        ("/arm/links", start_ns, _dumps({"deletions": [], "entities": _link_entities(robot, stamp)})),
    ]
    q = np.asarray(trajectory.q, dtype=np.float64)[logged]
    frames = robot.frames(q)  # (logged, 7, 4, 4), one batch FK call
    tools = robot.fk(q)  # (logged, 4, 4)
    times = np.asarray(trajectory.t, dtype=np.float64)
    for i, k in enumerate(logged):
        log_time = start_ns + int(round(float(times[k]) * 1e9))
        stamp = _stamp(log_time)
        poses = list(frames[i, 1:]) + [tools[i]]
        parents = [np.eye(4)] + list(frames[i, 1:])
        transforms = [
            _frame_transform(stamp, parent_id, child_id, np.linalg.solve(parent, pose))
            for parent_id, child_id, parent, pose in zip((FRAME,) + ARM_FRAMES[:-1], ARM_FRAMES, parents, poses)
        ]
        joints = [
            {
                "name": name,
                "position": _finite(trajectory.q[k, j]),
                "velocity": _finite(trajectory.qd[k, j]),
                "acceleration": _finite(trajectory.qdd[k, j]),
            }
            for j, name in enumerate(_JOINT_NAMES)
        ]
        payloads.append(("/arm/transforms", log_time, _dumps({"transforms": transforms})))
        payloads.append(("/arm/joints", log_time, _dumps({"timestamp": stamp, "joints": joints})))
    return payloads


def arm_stride(samples: int) -> int:
    """Every how many trajectory samples the arm channels are logged: 1 unless they would take more
    than half of LOG_BUDGET_BYTES."""
    return max(1, math.ceil(samples * ARM_BYTES_PER_SAMPLE / (LOG_BUDGET_BYTES // 2)))


def _stamp(ns: int) -> dict:
    return dict(zip(("sec", "nsec"), divmod(int(ns), 10**9)))


def _finite(x) -> float:
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"trajectory holds a non-finite value {x}")
    return x


def _frame_transform(stamp: dict, parent: str, child: str, pose: np.ndarray) -> dict:
    return {
        "timestamp": stamp,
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


def link_capsules_in_frames(robot: Robot) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """Each link's capsule pieces (segment ends a, b) in the link's own D-H frame i (capsules.hpp's model).

    Link i runs o_{i-1} -> o_{i-1} + d_i z_{i-1} -> o_i; a piece of zero length in the table is left out and a
    link with neither is one point (a sphere). These points are fixed in frame i whatever the joint angles.
    """
    frames = robot.frames(np.zeros(6))
    pieces = []
    for i in range(1, 7):
        back = np.linalg.inv(frames[i])
        local = lambda p: (back @ np.append(p, 1.0))[:3]  # noqa: E731, B023 (called in this iteration)
        start = frames[i - 1][:3, 3]
        middle = start + robot.d[i - 1] * frames[i - 1][:3, 2]
        end = frames[i][:3, 3]
        link = [
            (local(a), local(b))
            for a, b, length in ((start, middle, robot.d[i - 1]), (middle, end, robot.a[i - 1]))
            if length != 0
        ]
        pieces.append(link or [(local(start), local(start))])
    return pieces


def _link_entities(robot: Robot, stamp: dict) -> list[dict]:
    entities = []
    for i, (pieces, radius) in enumerate(zip(link_capsules_in_frames(robot), robot.link_radii), start=1):
        cylinders, spheres, lines = [], [], []
        for a, b in pieces:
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
        entity = _entity(
            f"link{i}",
            stamp,
            cylinders=cylinders,
            spheres=spheres,
            lines=lines,
            metadata={"radius_m": radius, "pieces": len(pieces)},
        )
        entity["frame_id"] = f"link{i}"
        entity["frame_locked"] = True
        entities.append(entity)
    return entities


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


def read_trajectory(path):
    """The bezga.Trajectory written to the log ``path`` (bit-exact), or None when the log has none."""
    from ..trajectory import Trajectory

    path = Path(path)
    records = _read_records(path)
    messages = records.messages.get("/trajectory")
    if not messages:
        return None
    message = records.decode("/trajectory", -1, TRAJECTORY_MAX_BYTES)
    try:
        arrays = {name: _decode_array(message[name], name) for name in _TRAJECTORY_ARRAYS}
        trajectory = Trajectory(
            **arrays,
            duration=_unreal(message["duration"]),
            rate=_unreal(message["rate"]),
            optimal_duration=_unreal(message["optimal_duration"]),
            max_velocity=np.array([_unreal(v) for v in message["max_velocity"]]),
            max_acceleration=np.array([_unreal(v) for v in message["max_acceleration"]]),
            max_tool_speed=_unreal(message["max_tool_speed"]),
            status=str(message.get("status", "")),
            reason=str(message.get("reason", "")),
        )
        _check_trajectory(trajectory)
        return trajectory
    except (AttributeError, KeyError, TypeError, ValueError, IndexError, RecursionError, OverflowError) as exc:
        raise ValueError(f"{path}: malformed /trajectory message: {type(exc).__name__}: {_escape(exc)[:300]}") from None


TRAJECTORY_MAX_BYTES = LOG_BUDGET_BYTES // 2
"""The longest /trajectory message read: what the writer allows its samples (TRAJECTORY_BYTES_PER_SAMPLE each)."""


def _check_trajectory(tr) -> None:
    """A trajectory read from a log is whole before anything draws it: one time axis of finite,
    non-decreasing samples from 0 to ``duration``, every array sized to it, finite positive limits."""
    t = tr.t
    if t.ndim != 1 or len(t) < 1:
        raise ValueError(f"t has shape {t.shape}, expected (samples,) with at least one sample")
    n = len(t)
    for name, shape in (("q", (n, 6)), ("qd", (n, 6)), ("qdd", (n, 6)), ("tool_speed", (n,)), ("s", (n,))):
        if getattr(tr, name).shape != shape:
            raise ValueError(f"{name} has shape {getattr(tr, name).shape}, expected {shape} (for {n} samples of t)")
    for name in ("t", *_TRAJECTORY_ARRAYS[1:]):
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
        if limits.shape != (6,) or not (limits > 0).all():
            raise ValueError(f"{name} must be six positive numbers, got {limits.tolist()}")
    if not tr.max_tool_speed > 0:
        raise ValueError(f"max_tool_speed must be positive (or Infinity), got {tr.max_tool_speed!r}")


# -- reading --------------------------------------------------------------------------------------


CONFIG_MAX_BYTES = 8 * 2**20
"""The largest /config message read (a robot table, a scenario of at most MAX_OBSTACLES boxes, GA settings)."""


@dataclass
class _Records:
    path: Path
    messages: dict[str, list[bytes]]  # topic -> JSON payloads, in log-time order, decoded on demand
    schemas: dict[str, str]  # topic -> schema name
    metadata: dict[str, dict[str, str]]

    def decode(self, topic: str, index: int, max_bytes: int):
        """Message ``index`` of ``topic`` as JSON, refused unread when longer than ``max_bytes``: what is
        then built from it bounds what its decoding may cost, so a small file of huge JSON is refused."""
        payload = self.messages[topic][index]
        if len(payload) > max_bytes:
            raise ValueError(
                f"{self.path}: a {topic} message of {len(payload):,} bytes, more than the {max_bytes:,} "
                f"that the log's own settings allow for it"
            )
        try:
            return json.loads(payload)
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"{self.path}: {topic} holds a message that is not JSON ({exc})") from None
        except RecursionError:
            raise ValueError(f"{self.path}: {topic} holds JSON nested too deeply to be a bezga log") from None


def read_log(path) -> PlanResult:
    """The PlanResult written to ``path``, equal to the original (bit-exact floats, same dtypes and shapes)."""
    return read_log_bundle(path).result


def read_log_bundle(path) -> LogBundle:
    """The result together with the robot, scenario, GA settings, extra and status it was logged with."""
    path = Path(path)
    return _bundle(path, _read_records(path))


def _bundle(path: Path, records: _Records) -> LogBundle:
    for topic in ("/config", "/result"):
        if not records.messages.get(topic):
            raise ValueError(f"{path}: not a bezga log (no {topic} message)")
    config = records.decode("/config", 0, CONFIG_MAX_BYTES)
    with _malformed(path):
        scenario_table = dict(config["scenario"])
        boxes = scenario_table["obstacles"]
        check_obstacle_count(len(boxes), "scenario.obstacles")
        scenario_table["obstacles"] = tuple(Box(**box) for box in boxes)
        scenario = Scenario(**scenario_table)
        ga = GAConfig(**config["ga"])
        robot = _logged_robot(config["robot"])
    message = records.decode("/result", -1, result_max_bytes(scenario, ga))  # bounded by the settings just read
    with _malformed(path):
        # Older logs lack the later fields (segments, the status's figures): their defaults; a
        # missing field without a default makes PlanResult raise TypeError below.
        values = {
            f.name: _decode_field(message[f.name], f.name, f.type)
            for f in fields(PlanResult)
            if f.name in message and f.name != "scenario"
        }
        if values.get("status") in ("complete", "interrupted"):  # a format-1 log: no plan status
            del values["status"]
        result = PlanResult(**values, scenario=scenario)
        _check_shapes(result)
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
def _malformed(path: Path):
    """What a damaged log raises while being rebuilt, as one ValueError naming the file."""
    try:
        yield
    except (AttributeError, KeyError, TypeError, ValueError, IndexError, RecursionError, OverflowError) as exc:
        raise ValueError(f"{path}: malformed bezga log: {type(exc).__name__}: {_escape(exc)[:300]}") from None


def result_max_bytes(scenario: Scenario, ga: GAConfig) -> int:
    """The longest /result message a run of these settings writes: LOG_BYTES_PER_POINT per point, two
    fitness values per generation, a clearance per box, and a fixed part."""
    return 2**20 + LOG_BYTES_PER_POINT * scenario.points + 64 * ga.generations + 64 * len(scenario.obstacles)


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
    if r.route.ndim != 2 or r.route.shape[1] != 3:
        raise ValueError(f"result.route has shape {r.route.shape}, expected (k, 3)")
    if r.min_clearance.ndim != 1:
        raise ValueError(f"result.min_clearance has shape {r.min_clearance.shape}, expected (boxes,)")
    if not 1 <= r.order <= 10:
        raise ValueError(f"result.order must be between 1 and 10, got {r.order}")


def _read_records(path: Path) -> _Records:
    """The records of the MCAP file ``path``, within LOG_BUDGET_BYTES of decompressed data.

    The file is read by hand over mcap's StreamReader with ``emit_chunks``: each chunk's declared
    uncompressed size is checked against what is left of the budget *before* it is decompressed,
    and decompression itself stops at the declared size, so a small file that unpacks to
    gigabytes (a decompression bomb) is refused instead of filling memory.
    """
    from mcap.records import Channel, Chunk, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader

    data = read_input(path, max_bytes=LOG_BUDGET_BYTES, what="bezga log")  # FileNotFoundError passes through
    if not data.startswith(_MCAP_MAGIC):
        raise ValueError(
            f"{path}: not an MCAP file (a bezga log starts with the MCAP magic bytes, this file "
            f"with {_escape(repr(data[:8]))})"
        )
    stream = io.BytesIO(data)
    budget = [LOG_BUDGET_BYTES - len(data)]
    schemas_by_id: dict[int, str] = {}
    topics: dict[int, tuple[str, int]] = {}
    found: list[tuple[int, int, int, bytes]] = []  # (log_time, order, channel, data)
    metadata: dict[str, dict[str, str]] = {}

    def take(record) -> None:
        if isinstance(record, Schema):
            schemas_by_id[record.id] = record.name
        elif isinstance(record, Channel):
            topics[record.id] = (record.topic, record.schema_id)
        elif isinstance(record, Message):
            found.append((record.log_time, len(found), record.channel_id, record.data))
        elif isinstance(record, Metadata):
            metadata[record.name] = dict(record.metadata)

    try:
        reader = StreamReader(stream, emit_chunks=True, validate_crcs=True, record_size_limit=LOG_BUDGET_BYTES)
        for record in reader.records:
            if isinstance(record, Chunk):
                for inner in _chunk_records(record, budget, path):
                    take(inner)
            else:
                take(record)
    except ValueError as exc:
        if str(exc).startswith(str(path)):  # ours: the budget
            raise
        raise _corrupt(path, stream, len(data), exc) from None
    except Exception as exc:  # noqa: BLE001 - mcap, zstandard and lz4 raise many kinds for a damaged file
        raise _corrupt(path, stream, len(data), exc) from None
    messages: dict[str, list] = {}
    schemas: dict[str, str] = {}
    for _, _, channel_id, payload in sorted(found, key=lambda m: (m[0], m[1])):
        if channel_id not in topics:
            raise ValueError(
                f"{path}: truncated or corrupt MCAP file: a message on channel {channel_id}, "
                "which no channel record defines"
            )
        topic, schema_id = topics[channel_id]
        messages.setdefault(topic, []).append(payload)
        schemas[topic] = schemas_by_id.get(schema_id, "")
    return _Records(path, messages, schemas, metadata)


def _chunk_records(chunk, budget: list[int], path: Path) -> list:
    """The records inside one chunk, decompressed only if its declared size fits what is left of the budget."""
    import zlib

    from mcap.stream_reader import breakup_chunk

    size = chunk.uncompressed_size
    if size > budget[0]:
        raise ValueError(
            f"{path}: a chunk declares {size:,} bytes uncompressed, more than the {max(budget[0], 0):,} "
            f"left of the {LOG_BUDGET_BYTES:,}-byte budget for a bezga log (a decompression bomb or "
            "a log too large to read)"
        )
    budget[0] -= size
    if chunk.compression == "zstd":
        import zstandard

        with zstandard.ZstdDecompressor().stream_reader(io.BytesIO(chunk.data)) as unpack:
            raw = unpack.read(size + 1)  # never more than declared (+1 to see a lie)
    elif chunk.compression == "lz4":
        try:
            import lz4.frame
        except ImportError:
            raise ValueError("an lz4 chunk, and the lz4 package is not installed") from None

        raw = lz4.frame.LZ4FrameDecompressor().decompress(chunk.data, max_length=size + 1)
    elif chunk.compression == "":
        raw = chunk.data
    else:
        raise ValueError(f"unknown chunk compression {chunk.compression!r}")
    if len(raw) != size:
        raise ValueError(
            f"a chunk declares {size:,} bytes uncompressed but holds {'more' if len(raw) > size else len(raw)}"
        )
    if chunk.uncompressed_crc and zlib.crc32(raw) != chunk.uncompressed_crc:
        raise ValueError("a chunk's CRC does not match its data")
    return breakup_chunk(dataclasses.replace(chunk, compression="", data=raw), validate_crc=False)


def _corrupt(path: Path, stream, size: int, exc: BaseException) -> ValueError:
    detail = str(exc) or type(exc).__name__
    return ValueError(
        f"{path}: truncated or corrupt MCAP file (at byte {min(stream.tell(), size):,} of {size:,}: "
        f"{_escape(detail)[:200]})"
    )


# -- summary --------------------------------------------------------------------------------------


def summarise_log(path) -> str:
    """The readable account of a log that ``bezga show LOG.mcap`` prints: the plan's status, reason and
    warnings first, then what was planned and how; ``run`` says whether the run completed."""
    from ..report.text import plural, status_text, vector

    path = Path(path)
    records = _read_records(path)
    bundle = _bundle(path, records)
    r, s, ga = bundle.result, bundle.scenario, bundle.ga
    inner = [f"P{j} {vector(p)}" for j, p in enumerate(r.control_points[1:-1], start=1)] if r.segments == 1 else []
    n = len(r.path)
    lines = [
        f"log          {path} (bezga {bundle.version}, log format "
        f"{records.metadata.get('bezga', {}).get('format', '?')})",
        f"status       {status_text(r)}",
        *[f"warning      {w}" for w in r.warnings],
        f"robot        {bundle.robot.name}",
        f"start, goal  {vector(s.start)} -> {vector(s.goal)} m, rpy {vector(s.rpy)} rad, {s.points} points",
        f"order        {r.order}"
        + (f"; control points {', '.join(inner)}" if inner else "")
        + (f"; composite path: {r.segments} segments joined C2" if r.segments > 1 else ""),
        f"fitness      {r.best_fitness:g} (best generation {r.best_generation}, "
        f"{'interrupted after' if r.interrupted else 'ran'} {r.generations_run} of {ga.generations} generations)",
        f"available    {r.total_available} of {4 * n} configurations; {plural(r.switches, 'switch', 'switches')}; "
        f"{plural(r.gaps, 'gap point')}"
        f" ({'feasible' if r.feasible else 'not feasible'})",
    ]
    if s.obstacles:
        clearance = ", ".join(
            f"box {i} {c:.4f} m" + (" (enters)" if c <= 0 else "") for i, c in enumerate(r.min_clearance)
        )  # boxes 0-based, as in the reasons and warnings
        lines.append(
            f"obstacles    {len(s.obstacles)}, safe distance {s.safe_distance:g} m; tool clearance {clearance}; "
            f"{plural(r.points_near_obstacles, 'point')} within the safe distance"
        )
    else:
        lines.append("obstacles    none")
    lines.append(
        f"GA           population {ga.population}, seed {r.seed}, objective {r.objective}, "
        f"{r.evaluations} evaluations, {r.threads} threads, wall time {r.wall_time:.3f} s"
    )
    lines.append(
        f"run          {bundle.run}"
        + (
            ""
            if bundle.run == "complete"
            else f" (the log holds the path as it stood after {r.generations_run} generations)"
        )
    )
    lines.append("channels")
    for topic in sorted(records.messages, key=lambda t: list(CHANNELS).index(t) if t in CHANNELS else len(CHANNELS)):
        count = len(records.messages[topic])
        lines.append(f"  {topic:<12} {records.schemas.get(topic, ''):<22} {count} message{'s' if count != 1 else ''}")
    return "\n".join(_escape(line) for line in lines)
