"""The seed's section 4.1: which arm configurations are available along a given path."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._arrays import as_bool_array, as_float_array, as_int, as_vector, show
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
    """Maximal runs of True in a 1-D mask as 1-based inclusive (first, last), as the seed writes '(1-281)'."""
    m = as_bool_array(mask, "mask")
    if m.ndim != 1:
        raise ValueError(f"mask must be 1-D, got shape {m.shape}")
    m = m.astype(np.int8)
    edges = np.diff(np.concatenate(([0], m, [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(s) + 1, int(e)) for s, e in zip(starts, ends)]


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
        """For each configuration C1..C4, the 1-based point ranges where it is available."""
        return [runs(self.available[:, k]) for k in range(self.available.shape[1])]

    @property
    def unavailable(self) -> np.ndarray:
        """1-based indices of the points where no configuration is available (red in Figure 3)."""
        return np.flatnonzero(~self.available.any(axis=1)) + 1

    @property
    def total(self) -> int:
        """Total available configurations, the seed's 847 for its straight line."""
        return int(self.available.sum())

    def report(self) -> str:
        lines = [f"{len(self.points)} points, {self.total} available configurations "
                 f"(of {4 * len(self.points)}), {len(self.unavailable)} points with none"]
        for k, name in enumerate(CONFIGURATIONS):
            lines.append(f"  C{k + 1} {name:<10} {int(self.available[:, k].sum()):5d} points: {format_runs(self.intervals[k])}")
        lines.append(f"  none          {len(self.unavailable):5d} points: {format_runs(runs(~self.available.any(axis=1)))}")
        return "\n".join(lines)


def survey(robot: Robot, points, rpy=(0.0, 0.0, 0.0)) -> Survey:
    """Availability of all eight branches and the paper's four configurations at each point, fixed orientation."""
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a bezga.Robot, got {type(robot).__name__}")
    array, _ = as_float_array(points, "points", (3,))
    if len(array) == 0:
        raise ValueError("points must hold at least one point, got shape (0, 3)")
    valid8 = robot.validity(array, rpy)
    return Survey(points=array, available8=valid8, available=Robot.arm_configurations(valid8))
