"""What a planning run gives back: the path, its fitness history and its analysis."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np


def score_text(objective: str, value: float) -> str:
    """An objective's score in words: ``"fitness (7) 956"`` for the seed's objective; for the
    executable one its band (cpp/include/bezga/objective_executable.hpp), e.g. ``"executable, clear;
    joint length 3.5 rad"``."""
    if objective != "executable":
        return f"fitness (7) {value:g}"
    if value < 1:
        return f"not executable: one branch covers {100 * value:.0f}% of the path"
    if value < 2:
        return "executable, but closer to an obstacle than the safe distance"
    return f"executable, clear; joint length {1 / (value - 2) - 1:.3g} rad" if value > 2 else "executable, clear"


@dataclass(eq=False)
class PlanResult:
    """One planning run (or the analysis of one given path, e.g. the straight line, order 1).

    Point indices are 0-based here; ``route`` rows are (configuration 0..3, first point, last point),
    inclusive. ``available`` counts the paper's four configurations; ``available8`` the eight IK branches.

    ``segments`` is 1 for one Bézier curve, whose ``control_points`` are (order + 1, 3); a composite
    path (issue 11, ``Planner.plan(order, segments=...)``) has ``segments > 1`` and ``control_points``
    of shape (segments, order + 1, 3): a C2 chain of order-``order`` curves, each segment's last
    point the next one's first. ``path`` is (n, 3) either way.
    """

    order: int
    control_points: np.ndarray = field(repr=False)  # (order + 1, 3); composite: (segments, order + 1, 3)
    path: np.ndarray = field(repr=False)  # (n, 3)
    fitness_history: np.ndarray = field(repr=False)  # (generations_run,) best fitness per generation
    mean_fitness_history: np.ndarray = field(repr=False)  # (generations_run,)
    best_fitness: float
    best_generation: int  # first generation (1-based) that reached best_fitness; 0 for a given path
    generations_run: int
    interrupted: bool
    available: np.ndarray = field(repr=False)  # (n, 4) bool
    available8: np.ndarray = field(repr=False)  # (n, 8) bool
    total_available: int  # sum of available (no lambda)
    switches: int  # configuration switches on the fewest-switch route (gap runs included), without the +2
    gaps: int  # points with no configuration
    feasible: bool  # no gap: some configuration at every point
    route: np.ndarray = field(repr=False)  # (k, 3) int: configuration, first, last
    route_configuration: np.ndarray = field(repr=False)  # (n,) int: the route's configuration per point, -1 in a gap
    joint_angles: np.ndarray = field(repr=False)  # (n, 6) along the route, NaN in gaps
    min_clearance: np.ndarray = field(repr=False)  # (boxes,) metres, 0 when the path enters a box
    near_obstacle: np.ndarray = field(repr=False)  # (n,) bool: point within the safe distance of some box
    points_near_obstacles: int  # near_obstacle.sum()
    objective: str  # "paper"
    evaluations: int  # objective evaluations computed (the rest came from the GA's cache)
    wall_time: float  # seconds
    threads: int
    seed: int
    # The executable objective's answer (issue 11; empty for the seed's objective): "executable",
    # "infeasible" (the roadmap proved no path exists: reason says why; no GA run) or "not-found".
    verdict: str = ""
    reason: str = ""
    verdict_code: str = ""  # the roadmap's code (cpp/include/bezga/roadmap.hpp)
    warning_text: str = ""  # static links near boxes, one per line
    roadmap_time: float = 0.0  # s
    segments: int = 1  # 1: one curve; > 1: a composite path (C2 chain), control_points (segments, order + 1, 3)

    @property
    def status(self) -> str:
        """"executable", "infeasible" or "not-found" for the executable objective; "" for the seed's."""
        return self.verdict

    @property
    def warnings(self) -> tuple[str, ...]:
        return tuple(line for line in self.warning_text.split("\n") if line)

    def __eq__(self, other) -> bool:
        if not isinstance(other, PlanResult):
            return NotImplemented
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                a, b = np.asarray(a), np.asarray(b)
                if a.shape != b.shape or not np.array_equal(a, b, equal_nan=a.dtype.kind == "f"):
                    return False
            elif a != b:
                return False
        return True

    def analyse(self, robot, scenario, *, max_joint_step=None):
        """The executable-path analysis (bezga.ExecutableReport) of this path for ``robot`` under ``scenario``:
        its orientation (rpy, goal_rpy), obstacles and safe distance."""
        from .executable import analyse_path  # executable -> robot -> ... keeps this module light

        return analyse_path(robot, self.path, rpy=scenario.rpy, goal_rpy=scenario.goal_rpy, obstacles=scenario.obstacles,
                            safe_distance=scenario.safe_distance, max_joint_step=max_joint_step)

    def score(self) -> str:
        """best_fitness in words, named by the objective (score_text)."""
        return score_text(self.objective, self.best_fitness)

    def trajectory(self, robot, max_velocity=None, max_acceleration=None, max_tool_speed=None, rate=250, *,
                   scenario=None):
        """The time-optimal trajectory (bezga.Trajectory) along this path's executable IK branch.

        The branch is the executable-path analysis' best one (``analyse``) under ``scenario``'s tool
        orientation (None: R = I at A and B, the seed's). Limits and ``rate`` as
        bezga.time_parameterize. ValueError when the path is not executable (no one branch from A to B).
        """
        from .executable import analyse_path
        from .trajectory import executable_joint_path, time_parameterize

        rpy, goal_rpy = ((0.0, 0.0, 0.0), None) if scenario is None else (scenario.rpy, scenario.goal_rpy)
        report = analyse_path(robot, self.path, rpy=rpy, goal_rpy=goal_rpy)
        return time_parameterize(robot, executable_joint_path(report), max_velocity=max_velocity,
                                 max_acceleration=max_acceleration, max_tool_speed=max_tool_speed, rate=rate)

    def summary(self) -> str:
        state = "interrupted after" if self.interrupted else "ran"
        shape = f"order {self.order}" if self.segments == 1 else f"{self.segments} order-{self.order} segments (C2)"
        return (f"{shape}: {self.score()} (generation {self.best_generation}, {state} "
                f"{self.generations_run}), {self.total_available} available configurations, "
                f"{self.switches} switches, {self.gaps} points with none"
                + (f", min clearance {', '.join(f'{c:.3f}' for c in self.min_clearance)} m" if len(self.min_clearance) else ""))
