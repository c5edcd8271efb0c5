"""What a planning run gives back: the path, its fitness history and its analysis."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, fields

import numpy as np

from . import _core
from .obstacle_distance import obstacle_names
from .scenario import Box, Scenario

STATUSES: tuple[str, ...] = tuple(_core.STATUSES)
"""The three status names, from the core's one table: "executable", "infeasible", "not-found"."""

EXECUTABLE, INFEASIBLE, NOT_FOUND = STATUSES


def score_text(objective: str, value: float) -> str:
    """An objective's score in words: ``"fitness (7) 956"`` for the paper's objective; for the
    executable one its band (cpp/include/bezga/planning/objective_executable.hpp), e.g. ``"one branch, clear;
    joint length 3.5 rad"``. A band is the objective's ranking, not the status: only ``status``
    says whether a path is executable."""
    if objective != "executable":
        return f"fitness (7) {value:g}"
    if value < 1:
        return f"fitness {value:.4g}: one branch covers {100 * value:.0f}% of the path"
    if value < 2:
        return f"fitness {value:.4g}: one branch, closer to an obstacle than the safe distance"
    return f"fitness {value:.4g}: one branch, clear" + (
        f"; joint length {1 / (value - 2) - 1:.3g} rad" if value > 2 else ""
    )


def _deprecated(old: str, new: str) -> None:
    warnings.warn(f"PlanResult.{old} is deprecated, use {new}", DeprecationWarning, stacklevel=3)


@dataclass(eq=False)
class PlanResult:
    """One planning run (or the analysis of one given path, e.g. the straight line, order 1).

    Point indices are 0-based here; ``route`` rows are (configuration 0..3, first point, last point),
    inclusive. ``available`` counts the paper's four configurations; ``available8`` the eight IK branches.

    ``segments`` is 1 for one Bézier curve, whose ``control_points`` are (order + 1, 3); a composite
    path (``Planner.plan(order, segments=...)``) has ``segments > 1`` and ``control_points``
    of shape (segments, order + 1, 3): a C2 chain of order-``order`` curves, each segment's last
    point the next one's first. ``path`` is (n, 3) either way.

    A result of the core (``from_core``) holds the core's arrays as read-only NumPy views of its
    own storage, without a copy; one built by hand (``PlanResult(**fields)``, as a log reader does)
    holds the arrays it is given.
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
    # (obstacles,) metres: the tool path's least distance to each obstacle in the scenario's numbering
    # (boxes, then the other shapes: named by obstacle_clearances()), 0 when it enters a box or a solid
    min_clearance: np.ndarray = field(repr=False)
    near_obstacle: np.ndarray = field(repr=False)  # (n,) bool: point within the safe distance of some obstacle
    points_near_obstacles: int  # near_obstacle.sum()
    objective: str  # "paper" or "executable"
    evaluations: int  # objective evaluations computed (the rest came from the GA's cache)
    wall_time: float  # seconds
    threads: int
    seed: int
    # The status (cpp/include/bezga/planning/status.hpp), for every result of both objectives: "executable" (a
    # controller may run the path as planned), "infeasible" (the roadmap proved no executable path
    # exists; reason says why) or "not-found" (reason says what the path lacks, in numbers).
    status: str = NOT_FOUND
    reason: str = ""
    verdict_code: str = ""  # the roadmap's code (cpp/include/bezga/planning/roadmap.hpp); "" without a roadmap
    warnings: tuple[str, ...] = ()  # each once: pieces left out of the clearance, the roadmap's notes
    roadmap_time: float = 0.0  # s
    segments: int = 1  # 1: one curve; > 1: a composite path (C2 chain), control_points (segments, order + 1, 3)
    # The analysis of this path the status was decided from (point indices 0-based, -1 where none):
    best_branch: int = -1  # 0..7 (bezga.BRANCHES order)
    coverage: float = 0.0  # of the best branch, [0, 1]
    within_precision: bool = False  # the joint motion stays on the path between the samples
    clearance: float = math.inf  # m: moving links (pinned pieces left out) and tool, along the best stretch
    clearance_index: int = -1  # the point
    clearance_link: int = -1  # 0..5 = link 1..6, 6 = the tool point
    clearance_box: int = -1  # index into scenario.obstacles (boxes, then the other shapes)
    tool_clearance: float = math.inf  # m: the tool point alone, along the whole path
    # m: the same as clearance with the link capsules instead of the meshes (the fitted margin the
    # planner's cost sees); equal to clearance for a robot without meshes
    capsule_clearance: float = math.inf
    self_collision_index: int = -1  # the first point where two parts of the arm collide, -1 when none
    self_collision_first: int = -1  # its parts: 0..5 = link 1..6, 6 = the tool mesh
    self_collision_second: int = -1
    wrist_margin: float = math.nan  # |sin θ5|, the minimum along the best stretch
    wrist_margin_index: int = -1
    min_wrist_margin: float = float(_core.DEFAULT_MIN_WRIST_MARGIN)  # the limit the status used
    # The tool rotation at each point, (n, 3, 3): the scenario's orientation, or with orientation
    # freedom (scenario.free_axis_rotation, tilt_tolerance) the one the path was planned with. A log
    # written before these fields gives (0, 3, 3) here: the scenario's orientation, see rotations().
    orientations: np.ndarray = field(default_factory=lambda: np.empty((0, 3, 3)), repr=False)
    # With orientation freedom: the (angle, tilt_x, tilt_y) profile at each point, (n, 3) rad, and its
    # Bézier control points, (order + 1, 3); (0, 3) without freedom.
    freedom: np.ndarray = field(default_factory=lambda: np.empty((0, 3)), repr=False)
    freedom_control_points: np.ndarray = field(default_factory=lambda: np.empty((0, 3)), repr=False)
    # With a changing orientation planned over its progress (objective="executable", goal_rpy): the
    # slerp fraction from R(rpy) to R(goal_rpy) at each point, (n,), rising from 0 to 1, and its Bézier
    # control points, (order + 1,); (0,) otherwise (the scenario's own slerp).
    fraction: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    fraction_control_points: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)
    # What it was planned for (orientation at A and B, obstacles, safe distance); None for a result
    # built by hand.
    scenario: Scenario | None = field(default=None, repr=False)

    @classmethod
    def from_core(cls, core: _core.PlanResult, scenario: Scenario | None = None) -> PlanResult:
        """The result of the core's ``_core.PlanResult``, field by field under the same names (its
        arrays are read-only views of the core's storage, no copy), planned for ``scenario``."""
        return cls(**{f.name: getattr(core, f.name) for f in fields(cls) if f.name != "scenario"}, scenario=scenario)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {', '.join(STATUSES)}, got {self.status!r}")
        if isinstance(self.warnings, str):
            raise TypeError("warnings must be a tuple of strings, got a string")
        self.warnings = tuple(dict.fromkeys(self.warnings))

    @property
    def has_own_orientations(self) -> bool:
        """Whether ``orientations`` are the plan's own rather than the scenario's slerp: with orientation
        freedom (``freedom``) or a planned progress of a changing orientation (``fraction``)."""
        return bool(len(self.freedom) or len(self.fraction))

    @property
    def executable(self) -> bool:
        """status == "executable": a controller may run this path as planned."""
        return self.status == EXECUTABLE

    @property
    def verdict(self) -> str:
        """Deprecated: ``status``."""
        _deprecated("verdict", "status")
        return self.status

    @property
    def warning_text(self) -> str:
        """Deprecated: ``warnings`` (a tuple)."""
        _deprecated("warning_text", "warnings")
        return "\n".join(self.warnings)

    def __eq__(self, other) -> bool:
        if not isinstance(other, PlanResult):
            return NotImplemented
        for f in fields(self):
            if f.name == "scenario":  # what it was planned for, not what it found (a log keeps it in /config)
                continue
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                a, b = np.asarray(a), np.asarray(b)
                if a.shape != b.shape or not np.array_equal(a, b, equal_nan=a.dtype.kind == "f"):
                    return False
            elif isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
                continue
            elif a != b:
                return False
        return True

    def _scenario(self, scenario, method: str) -> Scenario:
        if scenario is not None:
            if not isinstance(scenario, Scenario):
                raise TypeError(f"scenario must be a bezga.Scenario, got {type(scenario).__name__}")
            if scenario != self.scenario:  # the result's own scenario again changes nothing
                warnings.warn(
                    f"PlanResult.{method}(..., scenario=) with another scenario than the result's is "
                    "deprecated: a result knows its scenario (result.scenario)",
                    DeprecationWarning,
                    stacklevel=3,
                )
            return scenario
        if self.scenario is None:
            raise ValueError(
                f"this result does not know its scenario (scenario=None: built by hand); pass {method}(..., scenario=)"
            )
        return self.scenario

    def analyse(self, robot, scenario=None, *, max_joint_step=None):
        """The executable-path analysis (bezga.ExecutableReport) of this path for ``robot`` under the
        scenario it was planned for: its orientation (rpy, goal_rpy), obstacles and safe distance.
        ``scenario`` is deprecated (the result's own is used without it)."""
        return self._analysis(robot, self._scenario(scenario, "analyse"), max_joint_step)

    def _analysis(self, robot, scenario: Scenario, max_joint_step=None):
        from .executable import analyse_path  # executable -> robot -> ... keeps this module light

        return analyse_path(
            robot,
            self.path,
            rpy=scenario.rpy,
            goal_rpy=scenario.goal_rpy,
            orientations=self.orientations if self.has_own_orientations else None,
            obstacles=scenario.obstacles,
            safe_distance=scenario.safe_distance,
            max_joint_step=max_joint_step,
        )

    def score(self) -> str:
        """best_fitness in words, named by the objective (score_text); not the status."""
        return score_text(self.objective, self.best_fitness)

    def trajectory(
        self,
        robot,
        max_velocity=None,
        max_acceleration=None,
        max_tool_speed=None,
        rate=250,
        *,
        scenario=None,
        unsafe_ok: bool = False,
    ):
        """The time-optimal trajectory (bezga.Trajectory) along this path's executable IK branch, under the
        tool orientation the path was planned for. Limits and ``rate`` as bezga.time_parameterize.

        ValueError naming the status and the reason unless ``status == "executable"``. ``unsafe_ok=True``
        (for studies) returns one for any path one IK branch covers; the trajectory then says so
        (``Trajectory.unsafe``, ``.status``, ``.reason``). ``scenario`` is deprecated.
        """
        from .trajectory import executable_joint_path, time_parameterize

        if not isinstance(unsafe_ok, bool):
            raise TypeError(f"unsafe_ok must be True or False, got {unsafe_ok!r}")
        if self.status != EXECUTABLE and not unsafe_ok:
            raise ValueError(
                f"no trajectory for a path whose status is {self.status!r}: {self.reason} "
                f"(a controller must not run it; trajectory(..., unsafe_ok=True) returns one for a study)"
            )
        report = self._analysis(robot, self._scenario(scenario, "trajectory"))
        traj = time_parameterize(
            robot,
            executable_joint_path(report),
            max_velocity=max_velocity,
            max_acceleration=max_acceleration,
            max_tool_speed=max_tool_speed,
            rate=rate,
        )
        return traj.marked(self.status, self.reason)

    def obstacle_clearances(self) -> list[tuple[str, float]]:
        """``min_clearance`` named as the status names each obstacle: [("box 0", 0.12), ("sphere 0", 0.04)].
        Without a scenario (a result built by hand) the obstacles are "obstacle 0", ...."""
        values = [float(c) for c in self.min_clearance]
        if self.scenario is None:
            return [(f"obstacle {k}", c) for k, c in enumerate(values)]
        return list(zip(obstacle_names(self.scenario.obstacles), values))

    def summary(self) -> str:
        state = "interrupted after" if self.interrupted else "ran"
        shape = f"order {self.order}" if self.segments == 1 else f"{self.segments} order-{self.order} segments (C2)"
        notes = f"; {len(self.warnings)} warning{'s' if len(self.warnings) != 1 else ''}" if self.warnings else ""
        return (
            f"{shape}: {self.status} ({self.reason}){notes}; {self.score()} (generation {self.best_generation}, "
            f"{state} {self.generations_run}), {self.total_available} available configurations, "
            f"{self.switches} switches, {self.gaps} points with none"
            + (f", min clearance {self._clearance_text()} m" if len(self.min_clearance) else "")
        )

    def _clearance_text(self) -> str:
        """Each obstacle's clearance, bare in a scene of boxes only, else each named."""
        if self.scenario is None or all(isinstance(o, Box) for o in self.scenario.obstacles):
            return ", ".join(f"{c:.3f}" for c in self.min_clearance)
        return ", ".join(f"{name} {c:.3f}" for name, c in self.obstacle_clearances())
