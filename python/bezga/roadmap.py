"""The workspace roadmap: one answer per query at a fixed tool orientation.

    >>> answer = bezga.roadmap(robot, scenario)
    >>> answer.solvable, answer.code, answer.reason, answer.branch, answer.path

A grid of tool positions (step ``resolution``, default 3 cm) over the arm's reach, per IK branch
the joint angles from the SIMD batch kernel, edges between neighbours whose joints move
continuously, the whole arm's moving links and the tool kept clear of the boxes; A* from A to B
and every path found checked by the executable rule before it is returned. The C++ header
``cpp/include/bezga/planning/roadmap.hpp`` has the definitions and every verdict code.

A proof can be cross-checked: ``counterexample(robot, scene)`` looks for an executable, clear path
where the roadmap says there is none (the straight line, then the executable objective's GA).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._arrays import as_float, as_int
from .redundant_robot import not_a_six_joint_robot
from .robot import BRANCHES, Robot
from .scenario import Scenario, to_core_scenario

__all__ = ["DEFAULT_RESOLUTION", "Roadmap", "counterexample", "default_resolution", "roadmap"]

DEFAULT_RESOLUTION: float = _core.DEFAULT_ROADMAP_RESOLUTION


@dataclass(frozen=True, eq=False)
class Roadmap:
    """The roadmap's answer for one query."""

    solvable: bool
    code: str  # "solvable" or the verdict (roadmap.hpp lists them)
    reason: str  # in words
    branch: int  # the path's branch at A (bezga.BRANCHES order), -1 when not solvable
    path: np.ndarray = field(repr=False)  # (k, 3) polyline from A to B; "unresolved": the last refused one; else (0, 3)
    joints: np.ndarray = field(repr=False)  # (k, 6) joint angles along it
    # (k, 3) (angle, tilt_x, tilt_y) per vertex, rad, when the scene leaves the orientation free
    # (free_axis_rotation); (0, 3) otherwise
    freedom: np.ndarray = field(repr=False)
    # (k, 9) the tool rotation per vertex (row-major) when the orientation changes (goal_rpy another
    # rotation than rpy): R(rpy) at A, R(goal_rpy) at B; (0, 9) otherwise
    orientations: np.ndarray = field(repr=False)
    # With orientation freedom: the answer covers all of it (every rotation profile), not only the
    # sampled fixed rotations; only then is an unsolvable verdict a proof (docs/roadmap.md)
    covers_freedom: bool
    clear: bool  # clearance >= safe_distance
    clearance: float  # its smallest clearance, m (inf without boxes): the tool and the links not left out (warnings)
    arm_clearance: float  # the same with the left-out links a joint moves counted too (the reason quotes it)
    warnings: tuple[
        str, ...
    ]  # the links left out of the clearance (the base column, a link in a box at A or B), one each
    resolution: float  # m
    cached: bool  # the grid was reused from an earlier query
    build_time: float  # s, filling the grid's blocks this query read first (0 when it read none new)
    search_time: float  # s, obstacle pass + searches + checks
    time: float  # s, everything
    rounds: int
    expanded: int
    grid_points: int  # the lattice's points
    grid_blocks: int  # its blocks of 8 x 8 x 8 points, filled as queries first read them
    blocks_filled: int  # the blocks this query filled
    grid_bytes: int  # the grid's tables after this query, bytes
    # (k,) the slerp fraction of each vertex's orientation layer when the orientation changes (0 at A,
    # 1 at B, never falling); (0,) otherwise
    fractions: np.ndarray = field(default_factory=lambda: np.empty(0), repr=False)

    @property
    def branch_name(self) -> str:
        return BRANCHES[self.branch] if self.branch >= 0 else "none"

    def __str__(self) -> str:
        return f"{self.code}: {self.reason}"


def default_resolution(robot: Robot) -> float:
    """The grid step ``roadmap`` takes for this robot when ``resolution`` is None, m: ``DEFAULT_RESOLUTION``
    (3 cm) for an arm up to 0.75 m of reach (the paper arm's is 0.72 m), above it 3 cm scaled with the reach
    (3 cm * reach / 0.75 m), so that no arm's grid has more points than a 0.75 m arm's (docs/roadmap.md)."""
    if not isinstance(robot, Robot):
        raise not_a_six_joint_robot(robot)
    return float(_core.default_roadmap_resolution(robot._core))


def roadmap(
    robot: Robot,
    scene: Scenario,
    resolution: float | None = None,
    *,
    rate: float = 20.0,
    max_rounds: int = 40,
    cache: bool = True,
    cross_singularity: bool = True,
) -> Roadmap:
    """The roadmap's answer for ``scene`` (its start, goal, rpy, obstacles, safe distance, points).

    ``resolution`` (m) is the grid step, None for the default (``default_resolution(robot)``: 3 cm up to
    0.75 m of reach, scaled with the reach above it). ``rate`` (rad/m) is the largest joint
    move per metre an edge may make. A ``goal_rpy`` other than rpy is searched over the orientation
    layers from R(rpy) to R(goal_rpy) (docs/roadmap.md, "A changing orientation"); not with
    ``free_axis_rotation`` at the same time. ``cross_singularity`` False leaves out the passages made
    straight through the wrist singularity (docs/roadmap.md), which are tried only where every path
    found failed the check.
    """
    if not isinstance(robot, Robot):
        raise not_a_six_joint_robot(robot)
    if not isinstance(scene, Scenario):
        raise TypeError(f"scene must be a bezga.Scenario, got {type(scene).__name__}")
    h = 0.0
    if resolution is not None:
        h = as_float(resolution, "resolution")
        if not h > 0 or not math.isfinite(h):
            raise ValueError(f"resolution must be finite and above 0 (or None for the default), got {h:g}")
    rate = as_float(rate, "rate")
    if not rate > 0 or not math.isfinite(rate):
        raise ValueError(f"rate must be finite and above 0, got {rate:g}")
    max_rounds = as_int(max_rounds, "max_rounds")
    if max_rounds < 1:
        raise ValueError(f"max_rounds must be at least 1, got {max_rounds}")
    if not isinstance(cross_singularity, bool):
        raise ValueError(f"cross_singularity must be True or False, got {cross_singularity!r}")
    fields = _core.roadmap(robot._core, to_core_scenario(scene), h, rate, max_rounds, bool(cache), cross_singularity)
    fields["warnings"] = tuple(fields["warnings"])
    return Roadmap(**fields)


# The GA's search runs on the scene with its goal orientation turned by this much (rad, about the
# tool's x axis): then the planner has no fixed orientation and runs the executable objective's GA
# without asking the roadmap. Every path it finds is judged on the scene itself.
_GA_ONLY_TURN = 1e-9


def counterexample(
    robot: Robot,
    scene: Scenario,
    *,
    orders=(3,),
    population: int = 30,
    generations: int = 40,
    seed: int = 0,
    clearance: float = 0.0,
) -> str | None:
    """An executable path for a scene whose roadmap answer is unsolvable, described, or None.

    Tries the straight line, then for each order the executable objective's GA run without the
    roadmap. A path counts when ``bezga.analyse_path`` (the scene's orientation, boxes and safe
    distance) finds it executable with the tool and every link clear of every box: clearance > 0
    for the verdicts about collisions (``clearance=0``, the default), or at least ``clearance`` for
    a claim made at that distance (an end whose every branch brings a link within the safe
    distance: pass ``scene.safe_distance``). Such a path is one the roadmap's "infeasible" rules out. None means neither found one, which is what a
    proof of infeasibility must survive (it is no proof of its own).
    """
    from .executable import analyse_path
    from .planner import Planner
    from .scenario import GAConfig

    if not isinstance(robot, Robot):
        raise not_a_six_joint_robot(robot)
    if not isinstance(scene, Scenario):
        raise TypeError(f"scene must be a bezga.Scenario, got {type(scene).__name__}")
    if scene.goal_rpy is not None and tuple(scene.goal_rpy) != tuple(scene.rpy):
        raise ValueError(
            "counterexample needs a fixed tool orientation: scene.goal_rpy must be None or equal to scene.rpy"
        )

    def refutes(path) -> str | None:
        report = analyse_path(robot, path, rpy=scene.rpy, obstacles=scene.obstacles, safe_distance=scene.safe_distance)
        clear = (lambda d: d >= clearance) if clearance > 0 else (lambda d: d > 0)
        if report.executable and clear(report.tool_clearance) and clear(report.arm_clearance):
            return (
                f"executable on {report.best_branch_name} with tool clearance {report.tool_clearance:.3f} m "
                f"and arm clearance {report.arm_clearance:.3f} m"
            )
        return None

    found = refutes(Planner(robot, scene).straight_line().path)
    if found:
        return "the straight line: " + found
    roll, pitch, yaw = (float(v) for v in scene.rpy)
    # min_wrist_margin 0: the roadmap's rules know no wrist margin, so the search is not steered by one.
    ga_scene = dataclasses.replace(scene, goal_rpy=(roll + _GA_ONLY_TURN, pitch, yaw), min_wrist_margin=0.0)
    for order in orders:
        ga = GAConfig(objective="executable", population=population, generations=generations, seed=seed, threads=1)
        found = refutes(Planner(robot, ga_scene, ga).plan_without_roadmap(order).path)
        if found:
            return f"the GA's order-{order} path: " + found
    return None
