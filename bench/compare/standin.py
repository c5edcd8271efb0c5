"""STAND-IN, TEMPORARY: rough NumPy versions of bezga.analyse_path and Robot.arm_clearance (issue 5,
part 1, being written in the core at the same time), only so the benchmark harness can be written
and tried before they land. Not the library's analysis; removed once `bezga.analyse_path` exists.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import bezga

STANDIN_LINK_RADIUS = 0.04  # m, a guess


def arm_clearance(robot, q, boxes) -> np.ndarray | float:
    """Whole-arm clearance, links as capsules between frame origins (sampled, not exact)."""
    q = np.asarray(q, float)
    batched = q.ndim == 2
    out = np.array([_clearance_one(robot, qi, boxes) for qi in np.atleast_2d(q)])
    return out if batched else float(out[0])


def _clearance_one(robot, q, boxes) -> float:
    if not boxes:
        return np.inf
    origins = robot.frames(q)[:, :3, 3]
    t = np.linspace(0.0, 1.0, 12)[:, None, None]
    samples = ((1 - t) * origins[None, :-1] + t * origins[None, 1:]).reshape(-1, 3)
    best = np.inf
    for box in boxes:
        lo, hi = np.asarray(box.min), np.asarray(box.max)
        d = np.linalg.norm(np.maximum(np.maximum(lo - samples, samples - hi), 0.0), axis=1)
        best = min(best, d.min() - STANDIN_LINK_RADIUS)
    return float(best)


def analyse_path(robot, points, *, rpy=(0, 0, 0), goal_rpy=None, obstacles=(), safe_distance=0.05,
                 max_joint_step=None):
    points = np.asarray(points, float)
    n = len(points)
    step_limit = 0.02 * 999 / (n - 1) if max_joint_step is None else max_joint_step
    poses = np.tile(np.eye(4), (n, 1, 1))
    poses[:, :3, :3] = bezga.rotation_from_rpy(rpy)
    poses[:, :3, 3] = points
    q, valid = robot.ik(poses)
    best = (-1.0, 0, np.inf)
    for b in range(8):
        steps = np.abs((np.diff(q[:, b], axis=0) + np.pi) % (2 * np.pi) - np.pi).max(axis=1)
        ok = valid[1:, b] & valid[:-1, b] & (steps <= step_limit)
        covered = 0
        if valid[0, b]:
            bad = np.flatnonzero(~ok)
            covered = (bad[0] if len(bad) else n - 1) + 1
        coverage = covered / n
        largest = np.nanmax(steps[:covered - 1]) if covered > 1 else 0.0
        if coverage > best[0]:
            best = (coverage, b, largest)
    coverage, b, largest = best
    joints = q[:, b]
    clearance = arm_clearance(robot, np.nan_to_num(joints), list(obstacles)) if obstacles else np.full(n, np.inf)
    return SimpleNamespace(
        executable=coverage == 1.0, best_branch=b, coverage=coverage, joint_angles=joints, largest_step=largest,
        joint_length=float(np.nansum(np.linalg.norm(np.diff(joints, axis=0), axis=1))),
        cartesian_length=float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()),
        clearance=clearance, arm_clearance=float(np.min(clearance)))
