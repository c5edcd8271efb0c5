"""The planner: the paper's GA over Bézier control points, run in the C++ core."""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

from . import _core
from ._arrays import as_float_array, as_int
from .redundant_robot import not_a_six_joint_robot
from .result import PlanResult
from .robot import Robot
from .scenario import GAConfig, Scenario, to_core_ga, to_core_scenario

Progress = Callable[[int, float, float], bool | None]


MAX_SEGMENTS = 256


def _segments_value(segments) -> int:
    """ "auto" -> 0 (the core's kSegmentsAuto), an integer 1..MAX_SEGMENTS as it is; else ValueError."""
    if isinstance(segments, str) and segments == "auto":
        return 0
    if (
        isinstance(segments, (bool, np.bool_))
        or not isinstance(segments, (int, np.integer))
        or not 1 <= int(segments) <= MAX_SEGMENTS
    ):
        raise ValueError(f'segments must be "auto" or an integer between 1 and {MAX_SEGMENTS}, got {segments!r}')
    return int(segments)


class Planner:
    """Plans paths for one robot and scenario with one set of GA settings.

    ``plan()`` releases the GIL while the core works, so several threads may plan at once
    (each call is independent). ``cancel()``, from any thread, stops the plans running now:
    they return their partial result with ``interrupted=True``.
    """

    def __init__(self, robot: Robot, scenario: Scenario, ga: GAConfig | None = None):
        if not isinstance(robot, Robot):
            raise not_a_six_joint_robot(robot)
        if not isinstance(scenario, Scenario):
            raise TypeError(f"scenario must be a bezga.Scenario, got {type(scenario).__name__}")
        ga = GAConfig() if ga is None else ga
        if not isinstance(ga, GAConfig):
            raise TypeError(f"ga must be a bezga.GAConfig, got {type(ga).__name__}")
        self.robot, self.scenario, self.ga = robot, scenario, ga
        # The core checks what needs the robot: start and goal within reach and limits.
        self._core = _core.Planner(robot._core, to_core_scenario(scenario), to_core_ga(ga))
        # One cancel flag per running plan: with a single shared flag, a plan starting in one
        # thread cleared it and so swallowed a cancel() meant for a plan already running in another.
        self._running: set[_core.CancelFlag] = set()
        self._running_lock = threading.Lock()

    def plan(self, order: int = 3, segments: int | str = "auto", *, progress: Progress | None = None) -> PlanResult:
        """Run the GA for a Bézier curve of this order (1..10; 1 is the straight line).

        ``segments``: ``"auto"`` (the default) or a count 1..256. With the executable
        objective at a fixed orientation, ``"auto"`` plans one curve and, when that curve does not
        follow the roadmap's corridor (status would be "not-found"), a composite path: a
        C2-continuous chain of Bézier segments of order max(order, 3) through waypoints on the
        roadmap's polyline (2, 3, 4, 6, 8, ... segments until one is executable and clear). A
        count n > 1 asks for that chain directly (order >= 3; no GA run). With the paper's
        objective (or an orientation that changes, no roadmap) ``"auto"`` is one curve and n > 1
        is refused.

        A composite result has ``segments > 1``, ``order`` = its segments' order and
        ``control_points`` of shape (segments, order + 1, 3), segment s's last point being segment
        s + 1's first; ``path`` stays (n, 3), sampled by the chain's parameter. One curve:
        ``segments == 1`` and ``control_points`` (order + 1, 3). A composite result carries no GA
        history (``generations_run`` 0; ``evaluations`` counts the GA's and the chains').

        ``progress(generation, best, mean)`` is called after every generation; returning False
        stops the run (the result is then marked interrupted). Ctrl-C stops it too and raises
        KeyboardInterrupt with the generations done attached as ``.partial_result``.
        """
        order = as_int(order, "order")
        if not 1 <= order <= 10:
            raise ValueError(f"order must be between 1 and 10, got {order}")
        segments = _segments_value(segments)
        if progress is not None and not callable(progress):
            raise TypeError(f"progress must be callable, got {type(progress).__name__}")
        flag = _core.CancelFlag()
        with self._running_lock:
            self._running.add(flag)
        try:
            core_result, pending = self._core.plan(order, segments, progress, flag)
        finally:
            with self._running_lock:
                self._running.discard(flag)
        result = PlanResult.from_core(core_result, self.scenario)
        if pending is not None:
            pending.partial_result = result  # type: ignore[attr-defined]  # the generations done, for the caller
            raise pending
        return result

    def cancel(self) -> None:
        """Stop the plans of this planner that are running now (thread-safe); later plans are not affected."""
        with self._running_lock:
            for flag in self._running:
                flag.set()

    def evaluate(self, control_points) -> PlanResult:
        """The analysis of a given curve, (order + 1, 3) control points, under this scenario."""
        points, _ = as_float_array(control_points, "control_points", (3,))
        if not 2 <= len(points) <= 11:
            raise ValueError(f"control_points must have 2 to 11 rows (order 1 to 10), got {len(points)}")
        return PlanResult.from_core(self._core.evaluate(points), self.scenario)

    def straight_line(self) -> PlanResult:
        """The analysis of the straight line from start to goal (order 1)."""
        return PlanResult.from_core(self._core.straight_line(), self.scenario)

    def plan_without_roadmap(self, order: int = 3) -> PlanResult:
        """The GA alone (order 2..10): from a random population at the scenario's own orientation (a
        changing one at its slerp from rpy to goal_rpy), the roadmap not asked and no composite paths.
        What ``bezga.roadmap.counterexample`` runs to cross-check a verdict."""
        order = as_int(order, "order")
        if not 2 <= order <= 10:
            raise ValueError(f"order must be between 2 and 10 for plan_without_roadmap, got {order}")
        return PlanResult.from_core(self._core.plan_without_roadmap(order), self.scenario)

    def __repr__(self) -> str:
        return f"Planner({self.robot!r}, {self.scenario!r}, {self.ga!r})"


__all__ = ["Planner"]
