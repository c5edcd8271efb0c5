"""Time-optimal joint trajectories a controller can stream: TOPP-RA in the C++ core (trajectory.hpp).

    >>> traj = result.trajectory(robot)                      # along the plan's executable branch
    >>> traj = bezga.time_parameterize(robot, q_path)        # any joint path (n, 6), or (n, 7) for a RedundantRobot
    >>> traj.t, traj.q, traj.qd, traj.qdd, traj.duration, traj.tool_speed

The method (Pham & Pham, "A New Approach to Time-Optimal Path Parameterization based on
Reachability Analysis", IEEE T-RO 2018) and every definition are in cpp/include/bezga/trajectory/trajectory.hpp:
a not-a-knot cubic spline through the joint samples gives q'(s) and q''(s); per-joint velocity and
acceleration limits (the robot's ``max_velocity`` and ``max_acceleration`` unless overridden) and
an optional maximum tool speed are enforced at every grid point; the motion starts and ends at
rest and is sampled at ``rate`` Hz, its optimal duration rounded up to whole controller periods.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core
from ._arrays import as_float, as_float_array, as_vector
from .redundant_robot import RedundantRobot
from .robot import HELD_JOINT7_METHOD, Robot

__all__ = ["DEFAULT_RATE", "Trajectory", "time_parameterize"]

DEFAULT_RATE = float(_core.DEFAULT_CONTROLLER_RATE)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A joint trajectory sampled at ``rate`` Hz: K + 1 samples from rest at t = 0 to rest at t = duration."""

    t: np.ndarray = field(repr=False)  # (K + 1,) s, k / rate
    q: np.ndarray = field(repr=False)  # (K + 1, J) rad: J = 6, or 7 for a seven-joint arm
    qd: np.ndarray = field(repr=False)  # (K + 1, J) rad/s
    qdd: np.ndarray = field(repr=False)  # (K + 1, J) rad/s²
    tool_speed: np.ndarray = field(repr=False)  # (K + 1,) m/s of the tool point
    s: np.ndarray = field(repr=False)  # (K + 1,) the path parameter at each sample
    duration: float  # s, t[-1]
    optimal_duration: float  # s, TOPP-RA's optimum before rounding up to whole periods
    rate: float  # Hz
    max_velocity: np.ndarray = field(repr=False)  # (J,) rad/s, the limits used
    max_acceleration: np.ndarray = field(repr=False)  # (J,) rad/s²
    max_tool_speed: float = math.inf  # m/s; inf = none
    # The status of the path it follows (PlanResult.status) and its reason; "" for a joint path
    # given directly. unsafe: made for a path whose status is not "executable" (unsafe_ok=True).
    status: str = ""
    reason: str = ""

    @property
    def unsafe(self) -> bool:
        """Made for a path a controller must not run (status not "executable", unsafe_ok=True)."""
        return self.status not in ("", "executable")

    def marked(self, status: str, reason: str) -> Trajectory:
        """This trajectory labelled with the status and reason of the path it follows."""
        return dataclasses.replace(self, status=status, reason=reason)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Trajectory):
            return NotImplemented
        for name in self.__dataclass_fields__:
            a, b = getattr(self, name), getattr(other, name)
            if isinstance(a, np.ndarray):
                if a.shape != np.shape(b) or not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    def summary(self) -> str:
        tool = "" if math.isinf(self.max_tool_speed) else f", tool speed <= {self.max_tool_speed:g} m/s"
        unsafe = f"UNSAFE, for study only (path {self.status}: {self.reason}) " if self.unsafe else ""
        return (
            f"{unsafe}trajectory: {self.duration:.3f} s ({len(self.t)} samples at {self.rate:g} Hz; optimum "
            f"{self.optimal_duration:.4f} s), peak tool speed {self.tool_speed.max():.3f} m/s{tool}"
        )

    @property
    def joints(self) -> int:
        """J, the number of joints: 6, or 7 for a seven-joint arm."""
        return int(np.shape(self.q)[1])

    def columns(self) -> dict[str, np.ndarray]:
        """The samples as named columns: t, q1..qJ, qd1..qdJ, qdd1..qdJ, tool_speed, s (J = 6 or 7)."""
        out = {"t": self.t}
        for prefix, values in (("q", self.q), ("qd", self.qd), ("qdd", self.qdd)):
            out.update({f"{prefix}{j + 1}": values[:, j] for j in range(self.joints)})
        out["tool_speed"] = self.tool_speed
        out["s"] = self.s
        return out

    def write_csv(self, path) -> Path:
        """Write the samples as CSV (one row per sample, columns as ``columns()``; floats exact: repr)."""
        from .io.files import write_text

        columns = self.columns()
        rows = zip(*(values.tolist() for values in columns.values()))
        lines = [",".join(columns)] + [",".join(repr(x) for x in row) for row in rows]
        return write_text(path, "\n".join(lines) + "\n")  # a fresh temporary, then a rename: never through a link

    def write_parquet(self, path) -> Path:
        """Write the samples as Parquet (columns as ``columns()``; the limits, rate and durations as metadata)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = Path(path)
        table = pa.table(self.columns())
        metadata = {
            "rate": self.rate,
            "duration": self.duration,
            "optimal_duration": self.optimal_duration,
            "max_velocity": self.max_velocity.tolist(),
            "max_acceleration": self.max_acceleration.tolist(),
            "max_tool_speed": None if math.isinf(self.max_tool_speed) else self.max_tool_speed,
            "status": self.status,
            "reason": self.reason,
            "unsafe": self.unsafe,
        }
        import json

        from .io.files import write_atomic

        table = table.replace_schema_metadata({"bezga.trajectory": json.dumps(metadata)})
        return write_atomic(path, lambda stream: pq.write_table(table, stream))


def _limits(
    robot, max_velocity, max_acceleration, max_tool_speed, joints: int = 6
) -> tuple[np.ndarray, np.ndarray, float]:
    velocity = robot.max_velocity if max_velocity is None else as_vector(max_velocity, "max_velocity", joints)
    acceleration = (
        robot.max_acceleration if max_acceleration is None else as_vector(max_acceleration, "max_acceleration", joints)
    )
    for name, values, unit in (("max_velocity", velocity, "rad/s"), ("max_acceleration", acceleration, "rad/s²")):
        bad = np.flatnonzero(~(np.asarray(values) > 0))
        if bad.size:
            raise ValueError(f"{name}[{bad[0]}] must be > 0 ({unit}), got {values[bad[0]]:g}")
    tool = math.inf
    if max_tool_speed is not None:
        tool = as_float(max_tool_speed, "max_tool_speed")
        if not tool > 0:
            raise ValueError(f"max_tool_speed must be > 0 (m/s; None = no limit), got {tool:g}")
    return np.asarray(velocity, dtype=float), np.asarray(acceleration, dtype=float), tool


def _rate(rate) -> float:
    value = as_float(rate, "rate")
    if not (0 < value <= _core.MAX_CONTROLLER_RATE):
        raise ValueError(f"rate must be > 0 and at most {_core.MAX_CONTROLLER_RATE:g} Hz, got {value:g}")
    return value


def time_parameterize(
    robot: Robot | RedundantRobot,
    q_path,
    *,
    s=None,
    max_velocity=None,
    max_acceleration=None,
    max_tool_speed=None,
    rate=DEFAULT_RATE,
) -> Trajectory:
    """The time-optimal trajectory along the joint path ``q_path`` (n, J), n >= 2, from rest to rest:
    J = 6 for a ``bezga.Robot``, 7 for a ``bezga.RedundantRobot`` (the tool speed from its seven-joint FK).

    ``s`` (n,) strictly increasing path-parameter values of the samples (None: i / (n - 1), the Bézier
    parameter of a planned path's points). ``max_velocity`` (J,) rad/s and ``max_acceleration`` (J,)
    rad/s² override the robot's; ``max_tool_speed`` (m/s) limits the tool point's speed (None: no
    limit). ``rate`` (Hz) is the controller's. Raises ValueError naming the argument.
    """
    if isinstance(robot, RedundantRobot):
        return _time_parameterize_seven(robot, q_path, s, max_velocity, max_acceleration, max_tool_speed, rate)
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a bezga.Robot or bezga.RedundantRobot, got {type(robot).__name__}")
    if robot.ik_method == HELD_JOINT7_METHOD:
        raise ValueError(
            f"robot {robot.name!r} is the six-joint sub-arm of a seven-joint arm: its trajectory would leave "
            "joint 7 out, so it is no motion of the arm (give the RedundantRobot and its (n, 7) joints, or "
            "RedundantPlanResult.trajectory(robot))"
        )
    path, batched = as_float_array(q_path, "q_path", (6,))
    if not batched or len(path) < 2:
        raise ValueError(f"q_path must have shape (n, 6) with n >= 2, got {np.shape(q_path)}")
    grid = None
    if s is not None:
        grid, _ = as_float_array(s, "s", (len(path),), allow_batch=False)
        grid = grid[0]
    velocity, acceleration, tool = _limits(robot, max_velocity, max_acceleration, max_tool_speed)
    r = _core.time_parameterize(robot._core, path, grid, velocity.tolist(), acceleration.tolist(), tool, _rate(rate))
    return _trajectory(r, velocity, acceleration, tool)


def _time_parameterize_seven(robot, q_path, s, max_velocity, max_acceleration, max_tool_speed, rate) -> Trajectory:
    path, batched = as_float_array(q_path, "q_path", (7,))
    if not batched or len(path) < 2:
        raise ValueError(f"q_path must have shape (n, 7) with n >= 2 for a seven-joint arm, got {np.shape(q_path)}")
    grid = None
    if s is not None:
        grid, _ = as_float_array(s, "s", (len(path),), allow_batch=False)
        grid = grid[0]
    velocity, acceleration, tool = _limits(robot, max_velocity, max_acceleration, max_tool_speed, joints=7)
    r = _core.time_parameterize_redundant(
        robot._core, path, grid, velocity.tolist(), acceleration.tolist(), tool, _rate(rate)
    )
    return _trajectory(r, velocity, acceleration, tool)


def _trajectory(r: dict, velocity: np.ndarray, acceleration: np.ndarray, tool: float) -> Trajectory:
    return Trajectory(
        t=r["t"],
        q=r["q"],
        qd=r["qd"],
        qdd=r["qdd"],
        tool_speed=r["tool_speed"],
        s=r["s"],
        duration=float(r["duration"]),
        optimal_duration=float(r["optimal_duration"]),
        rate=float(r["rate"]),
        max_velocity=velocity,
        max_acceleration=acceleration,
        max_tool_speed=tool,
    )


def executable_joint_path(report) -> np.ndarray:
    """The joint path (n, 6) along an executable report's best branch; ValueError unless executable."""
    if not report.executable:
        if report.coverage == 1:  # one branch covers it, the joint interpolation leaves the path
            raise ValueError(f"path is not executable: between its samples, {report.deviation_text()}")
        raise ValueError(
            f"path is not executable: its best IK branch covers {report.coverage:.1%} of the points "
            f"(a trajectory needs one continuous branch from A to B)"
        )
    return np.asarray(report.joint_angles, dtype=float)
