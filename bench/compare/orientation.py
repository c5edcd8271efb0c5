"""Tool orientations for the orientation benchmarks: fixed rotations about the tool axis, the tool
turned 90 deg about x, whether the Scenario takes the orientation freedom, and the independent check
of the tool axis along a joint path.

The rotation at a path point turned by psi about the tool's own z axis is R(rpy) Rz(psi); every
function here works on rotation matrices and converts to rpy (R = Rz(yaw) Ry(pitch) Rx(roll), the
seed's convention) only where bezga's Python API asks for rpy.
"""

from __future__ import annotations

import math

import numpy as np

import bezga

GIMBAL_LOCK = 1.0 - 1e-12  # |R[2, 0]| above this: pitch is +-90 deg, only yaw - roll is defined


def rz(psi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rpy_of(rotation: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) with rotation_from_rpy(rpy) == rotation; at pitch +-90 deg roll is 0."""
    R = np.asarray(rotation, dtype=float)
    if abs(R[2, 0]) > GIMBAL_LOCK:
        pitch = math.copysign(math.pi / 2, -R[2, 0])
        # R = Rz(yaw) Ry(+-pi/2): its first column is (0, 0, -+1), its second (-sin yaw, cos yaw, 0)
        return 0.0, pitch, math.atan2(-R[0, 1], R[1, 1])
    return math.atan2(R[2, 1], R[2, 2]), math.asin(-R[2, 0]), math.atan2(R[1, 0], R[0, 0])


def rotated_rpy(rpy, psi: float) -> tuple[float, float, float]:
    """The rpy of R(rpy) Rz(psi): the same tool axis, turned by psi about it."""
    return rpy_of(bezga.rotation_from_rpy(rpy) @ rz(psi))


def fixed_rotations(count: int = 36) -> np.ndarray:
    """count angles over a full turn, 0 first: 0, 10, ..., 350 deg for 36."""
    return np.arange(count) * (2 * math.pi / count)


def turned_tool(robot: bezga.Robot) -> bezga.Robot:
    """The robot with its tool turned 90 deg about the flange's x axis: the tool axis is perpendicular
    to joint 6's, so a rotation about it moves theta4..theta6 (and not only theta6)."""
    T = np.eye(4)
    T[:3, :3] = rx(math.pi / 2)
    return robot.with_tool(T)


def tools(robot: bezga.Robot) -> dict[str, bezga.Robot]:
    """The two tools every orientation benchmark runs: the preset's (identity) and the turned one."""
    return {"identity": robot, "turned-x90": turned_tool(robot)}


def freedom_keywords(case: str) -> dict:
    """The Scenario keywords of a benchmark case: (a) fixed, (b) the rotation about the tool axis free
    over [-180, 180] deg, (c) (b) and a 5 deg tilt tolerance."""
    if case == "a":
        return {}
    if case == "b":
        return {"free_axis_rotation": (-math.pi, math.pi)}
    if case == "c":
        return {"free_axis_rotation": (-math.pi, math.pi), "tilt_tolerance": math.radians(5.0)}
    raise ValueError(f"case must be 'a', 'b' or 'c', got {case!r}")


def tool_axis_error(robot: bezga.Robot, q: np.ndarray, axis) -> np.ndarray:
    """(n,) angle (rad) between the tool's z axis at joint angles q (n, 6), by forward kinematics,
    and ``axis`` (3,) or (n, 3): a check of the path that uses neither IK nor the analysis."""
    T = np.asarray(robot.fk(np.asarray(q, dtype=float)))
    z = T[..., :3, 2].reshape(-1, 3)
    target = np.broadcast_to(np.asarray(axis, dtype=float), z.shape)
    target = target / np.linalg.norm(target, axis=1, keepdims=True)
    cross = np.linalg.norm(np.cross(z, target), axis=1)
    return np.arctan2(cross, (z * target).sum(axis=1))


def tool_position_error(robot: bezga.Robot, q: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(n,) distance (m) between the tool point at joint angles q (n, 6), by forward kinematics, and points (n, 3)."""
    T = np.asarray(robot.fk(np.asarray(q, dtype=float)))
    return np.linalg.norm(T[..., :3, 3].reshape(-1, 3) - np.asarray(points, dtype=float), axis=1)
