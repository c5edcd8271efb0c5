"""Writing a planning run as an MCAP log: everything is encoded in memory first, then the file is
written atomically (whole or not at all)."""

from __future__ import annotations

import io
import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
from mcap.writer import Writer

from ... import _core
from ...result import PlanResult
from ...robot import BRANCHES, CONFIGURATIONS, Robot
from ...scenario import GAConfig, Scenario
from ..files import write_atomic
from . import codec, foxglove
from . import format as _format
from .format import (
    CHANNELS,
    FORMAT,
    TRAJECTORY_ARRAYS,
    TRAJECTORY_CHANNELS,
    arm_stride,
    check_loggable,
    schema_text,
)

_TICK_NS = 1_000_000  # log_time is a counter from the time of writing, 1 ms per message: order, not timing
Payload = tuple[str, int, bytes]  # (topic, log_time in ns, JSON bytes)


def write_log(
    path,
    result: PlanResult,
    *,
    robot: Robot,
    scenario: Scenario,
    ga: GAConfig,
    extra: dict | None = None,
    trajectory=None,
    seven_joint_arm=None,
) -> Path:
    """Write one planning run to the MCAP file ``path`` and return the path.

    A seven-joint arm's run logs its sub-arm's plan (``robot`` the sub-arm) with the seven-joint
    ``trajectory`` and ``seven_joint_arm``, the ``bezga.RedundantRobot`` whose links and frames are drawn
    (without a trajectory nothing is drawn and it is not needed).
    The file appears whole or not at all: it is written under a temporary name in the same folder,
    fsynced and renamed over ``path``. An interrupted result is logged completely, marked interrupted.
    """
    # Encode everything before touching the disk, so that bad input leaves no file behind at all.
    data = encode_log(
        result,
        robot=robot,
        scenario=scenario,
        ga=ga,
        extra=extra,
        trajectory=trajectory,
        seven_joint_arm=seven_joint_arm,
    )
    return write_atomic(Path(path), lambda stream: stream.write(data))


def encode_log(
    result: PlanResult,
    *,
    robot: Robot,
    scenario: Scenario,
    ga: GAConfig,
    extra: dict | None = None,
    trajectory=None,
    seven_joint_arm=None,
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
    payloads = _run_payloads(result, robot, scenario, ga, extra, start_ns=time.time_ns())
    channels = dict(CHANNELS)
    if trajectory is not None:
        payloads += _trajectory_payloads(trajectory, robot, seven_joint_arm, start_ns=payloads[-1][1] + _TICK_NS)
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


def scenario_dict(scenario: Scenario) -> dict:
    """The scenario as plain values: its fields, each box as {min, max} (as before shapes), each
    shape as {kind, ...} (a mesh's and a point cloud's geometry are in /scene, cell_<i>)."""
    from ...obstacles import SHAPE_TYPES, Cylinder, Mesh, PointCloud, Sphere

    plain = asdict(replace(scenario, obstacles=tuple(o for o in scenario.obstacles if not isinstance(o, SHAPE_TYPES))))
    plain["obstacles"] = list(plain["obstacles"])
    for shape in (o for o in scenario.obstacles if isinstance(o, SHAPE_TYPES)):
        if isinstance(shape, Sphere):
            plain["obstacles"].append({"kind": "sphere", "center": list(shape.center), "radius": shape.radius})
        elif isinstance(shape, Cylinder):
            pose = [list(row) for row in shape.pose]
            plain["obstacles"].append(
                {"kind": "cylinder", "pose": pose, "radius": shape.radius, "length": shape.length}
            )
        elif isinstance(shape, Mesh):
            plain["obstacles"].append({"kind": "mesh", "path": shape.path, "scale": shape.scale})
        elif isinstance(shape, PointCloud):
            plain["obstacles"].append({"kind": "point cloud", "radius": shape.radius, "points": len(shape.points)})
    return plain


def _run_payloads(result, robot, scenario, ga, extra, start_ns: int) -> list[Payload]:
    """/config, /scene, /generation and /result, in the order they go into the file."""
    config = {
        "bezga_version": _core.__version__,
        "robot": robot.to_dict(),
        "scenario": scenario_dict(scenario),
        "ga": asdict(ga),
        "configurations": list(CONFIGURATIONS),
        "branches": list(BRANCHES),
        "extra": codec.plain(extra if extra is not None else {}, "extra"),
    }
    if not isinstance(config["extra"], dict):
        raise TypeError(f"extra must be a dict, got {type(extra).__name__}")
    payloads = [
        ("/config", codec.dumps(config)),
        ("/scene", codec.dumps(foxglove.scene_update(result, scenario, start_ns + _TICK_NS))),
    ]
    payloads += [
        ("/generation", codec.dumps({"generation": g + 1, "best": codec.real(best), "mean": codec.real(mean)}))
        for g, (best, mean) in enumerate(zip(result.fitness_history, result.mean_fitness_history))
    ]
    # The plan's own status, reason and warnings are PlanResult fields; "run" is the run's completeness.
    message = {"run": _run(result)}
    # The scenario travels in /config (the result's own, when it has one).
    message.update({name: codec.encode_field(getattr(result, name), name) for name, _ in codec.result_fields()})
    payloads.append(("/result", codec.dumps(message)))
    return [(topic, start_ns + sequence * _TICK_NS, data) for sequence, (topic, data) in enumerate(payloads)]


def _run(result: PlanResult) -> str:
    return "interrupted" if result.interrupted else "complete"


def _trajectory_payloads(trajectory, robot: Robot, seven_joint_arm, start_ns: int) -> list[Payload]:
    """/trajectory and /arm/links at ``start_ns``, then /arm/transforms and /arm/joints on the
    trajectory's time axis (sample time t at start_ns + t), every ``arm_stride``-th sample and the last.
    A seven-joint trajectory's arm is ``seven_joint_arm`` (its links and frames, all seven)."""
    from ...redundant_robot import RedundantRobot
    from ...trajectory import Trajectory

    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory must be a bezga.Trajectory, got {type(trajectory).__name__}")
    if trajectory.joints == 6:
        if seven_joint_arm is not None:
            raise ValueError("seven_joint_arm is for a seven-joint trajectory; this one has six joints")
        drawn: Robot | RedundantRobot = robot
        links = foxglove.arm_links(robot, start_ns)
    else:
        if not isinstance(seven_joint_arm, RedundantRobot):
            raise TypeError(
                "a seven-joint trajectory is drawn on its arm: seven_joint_arm must be a bezga.RedundantRobot, "
                f"got {type(seven_joint_arm).__name__}"
            )
        drawn = seven_joint_arm
        links = foxglove.seven_joint_arm_links(seven_joint_arm, start_ns)
    samples = len(trajectory.t)
    _format.check_trajectory_loggable(samples, trajectory.duration, trajectory.rate)
    stride = arm_stride(samples, trajectory.joints)
    logged = np.unique(np.append(np.arange(0, samples, stride), samples - 1))  # every stride-th sample and the last
    times = np.asarray(trajectory.t, dtype=np.float64)
    payloads = [
        ("/trajectory", start_ns, codec.dumps(_trajectory_message(trajectory))),
        ("/arm/links", start_ns, codec.dumps(links)),
    ]
    q = np.asarray(trajectory.q, dtype=np.float64)[logged]
    frames = drawn.frames(q)  # (logged, J + 1, 4, 4), one batch FK call
    tools = drawn.fk(q)  # (logged, 4, 4)
    for i, k in enumerate(logged):
        log_time = start_ns + int(round(float(times[k]) * 1e9))
        joints = foxglove.joint_states(log_time, trajectory.q[k], trajectory.qd[k], trajectory.qdd[k])
        payloads.append(
            ("/arm/transforms", log_time, codec.dumps(foxglove.frame_transforms(log_time, frames[i], tools[i])))
        )
        payloads.append(("/arm/joints", log_time, codec.dumps(joints)))
    return payloads


def _trajectory_message(trajectory) -> dict:
    """/trajectory: the samples (arrays as in /result), the rate, durations, limits, status and reason."""
    message: dict[str, object] = {
        name: codec.encode_array(np.asarray(getattr(trajectory, name), dtype=np.float64), f"trajectory.{name}")
        for name in TRAJECTORY_ARRAYS
    }
    message.update(
        rate=codec.real(trajectory.rate),
        duration=codec.real(trajectory.duration),
        optimal_duration=codec.real(trajectory.optimal_duration),
        max_velocity=[codec.real(v) for v in trajectory.max_velocity],
        max_acceleration=[codec.real(v) for v in trajectory.max_acceleration],
        max_tool_speed=codec.real(trajectory.max_tool_speed),
        status=trajectory.status,
        reason=trajectory.reason,
        unsafe=trajectory.unsafe,
    )
    return message


def _write_mcap(stream, payloads: list[Payload], metadata: dict[str, str], channels: dict[str, str] = CHANNELS) -> None:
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
