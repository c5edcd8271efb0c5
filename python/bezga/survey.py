"""The seed's section 4.1: which arm configurations are available along a given path."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._arrays import as_bool_array, as_float_array, as_int, as_vector, show
from .report.text import vector
from .robot import CONFIGURATIONS, Robot
from .scenario import MAX_POINTS


def straight_line(start, goal, points: int = 1000) -> np.ndarray:
    """``points`` tool positions equally spaced from ``start`` to ``goal`` (both included), (points, 3)."""
    a, b = np.array(as_vector(start, "start", 3)), np.array(as_vector(goal, "goal", 3))
    n = as_int(points, "points")
    if not 2 <= n <= MAX_POINTS:  # as a Scenario; and a huge n would exhaust memory in linspace
        raise ValueError(f"points must be {'at least 2' if n < 2 else f'at most {MAX_POINTS}'}, got {show(n)}")
    t = np.linspace(0.0, 1.0, n)[:, None]
    return (1.0 - t) * a + t * b


def runs(mask) -> list[tuple[int, int]]:
    """Maximal runs of True in a 1-D mask as 0-based inclusive (first, last) point indices: the seed's
    '(1-281)', 1-based, is (0, 280) here (docs/outputs.md: point numbers are 0-based everywhere)."""
    m = as_bool_array(mask, "mask")
    if m.ndim != 1:
        raise ValueError(f"mask must be 1-D, got shape {m.shape}")
    m = m.astype(np.int8)
    edges = np.diff(np.concatenate(([0], m, [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(s), int(e) - 1) for s, e in zip(starts, ends)]


def format_runs(intervals: list[tuple[int, int]]) -> str:
    return ", ".join(f"({a}-{b})" for a, b in intervals) if intervals else "none"


@dataclass(frozen=True)
class Survey:
    """Availability of the arm configurations at each point of a path."""

    points: np.ndarray = field(repr=False)  # (N, 3)
    available8: np.ndarray = field(repr=False)  # (N, 8) bool, one column per IK branch
    available: np.ndarray = field(repr=False)  # (N, 4) bool, the paper's configurations C1..C4

    @property
    def intervals(self) -> list[list[tuple[int, int]]]:
        """For each configuration C1..C4, the 0-based point ranges (first, last) where it is available."""
        return [runs(self.available[:, k]) for k in range(self.available.shape[1])]

    @property
    def unavailable(self) -> np.ndarray:
        """0-based indices of the points where no configuration is available (red in Figure 3)."""
        return np.flatnonzero(~self.available.any(axis=1))

    @property
    def total(self) -> int:
        """Total available configurations, the seed's 847 for its straight line."""
        return int(self.available.sum())

    def report(self) -> str:
        """The totals and each configuration's intervals (0-based point numbers, said in the first line)."""
        lines = [
            f"{_count(len(self.points))}, {self.total} available configurations "
            f"(of {4 * len(self.points)}), {_count(len(self.unavailable))} with none (point numbers 0-based)"
        ]
        for k, name in enumerate(CONFIGURATIONS):
            lines.append(
                f"  C{k + 1} {name:<10} {_count(int(self.available[:, k].sum()), 5)}: {format_runs(self.intervals[k])}"
            )
        lines.append(
            f"  none          {_count(len(self.unavailable), 5)}: {format_runs(runs(~self.available.any(axis=1)))}"
        )
        return "\n".join(lines)


def _count(n: int, width: int = 0) -> str:
    return f"{n:{width}d} point" + ("" if n == 1 else "s")


def why_none(robot: Robot, line: Survey, rpy=(0.0, 0.0, 0.0)) -> list[str]:
    """Why the points of ``line`` with no configuration have none, in a line or two: the wrist centre
    out of the arm's reach at this tool orientation, or reached but only outside the joint limits.
    Empty when every point has a configuration."""
    missing = line.unavailable
    if missing.size == 0:
        return []
    excess = np.array([robot.reach_excess(line.points[i], rpy) for i in missing])
    far = int((excess > 0).sum())
    vec = vector(rpy)
    lines = []
    if far:
        lines.append(
            f"{_count(far)} with none {'is' if far == 1 else 'are'} out of {robot.name}'s reach with the tool "
            f"at rpy {vec} (the wrist centre up to {excess.max():.3f} m beyond it): move the line into "
            f"the workspace or try another orientation (--rpy)"
        )
    if far < missing.size:
        lines.append(
            f"{_count(int(missing.size - far))} with none {'is' if missing.size - far == 1 else 'are'} "
            f"within reach at rpy {vec}, but every IK solution there leaves {robot.name}'s joint limits"
        )
    if not np.allclose(rpy, (np.pi, 0.0, 0.0)):
        down = int(Robot.arm_configurations(robot.validity(line.points[missing], (np.pi, 0.0, 0.0))).any(axis=1).sum())
        lines.append(
            f"with the tool pointing down (--rpy {np.pi:.4f} 0 0), {down or 'none'} of them "
            f"{'has' if down == 1 else 'have'} a configuration"
        )
    return lines


def survey(robot: Robot, points, rpy=(0.0, 0.0, 0.0)) -> Survey:
    """Availability of all eight branches and the paper's four configurations at each point, fixed orientation."""
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a bezga.Robot, got {type(robot).__name__}")
    array, _ = as_float_array(points, "points", (3,))
    if len(array) == 0:
        raise ValueError("points must hold at least one point, got shape (0, 3)")
    valid8 = robot.validity(array, rpy)
    return Survey(points=array, available8=valid8, available=Robot.arm_configurations(valid8))
