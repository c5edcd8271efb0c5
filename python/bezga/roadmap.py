"""The workspace roadmap: one answer per query at a fixed tool orientation (issue 11).

    >>> answer = bezga.roadmap(robot, scenario)
    >>> answer.solvable, answer.code, answer.reason, answer.branch, answer.path

A grid of tool positions (step ``resolution``, default 3 cm) over the arm's reach, per IK branch
the joint angles from the SIMD batch kernel, edges between neighbours whose joints move
continuously, the whole arm's moving links and the tool kept clear of the boxes; A* from A to B
and every path found checked by the executable rule before it is returned. The C++ header
``cpp/include/bezga/roadmap.hpp`` has the definitions and every verdict code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._arrays import as_float, as_int
from .robot import BRANCHES, Robot
from .scenario import Scenario

__all__ = ["DEFAULT_RESOLUTION", "Roadmap", "roadmap"]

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
    clear: bool  # clearance >= safe_distance
    clearance: float  # its smallest clearance, m (inf without boxes): the tool and the links not left out (warnings)
    arm_clearance: float  # the same with the left-out links a joint moves counted too (the reason quotes it)
    warnings: tuple[str, ...]  # the links left out of the clearance (the base column, a link in a box at A or B), one each
    resolution: float  # m
    cached: bool  # the grid was reused from an earlier query
    build_time: float  # s, grid build (0 when cached)
    search_time: float  # s, obstacle pass + searches + checks
    time: float  # s, everything
    rounds: int
    expanded: int

    @property
    def branch_name(self) -> str:
        return BRANCHES[self.branch] if self.branch >= 0 else "none"

    def __str__(self) -> str:
        return f"{self.code}: {self.reason}"


def roadmap(robot: Robot, scene: Scenario, resolution: float | None = None, *, rate: float = 20.0,
            max_rounds: int = 40, cache: bool = True) -> Roadmap:
    """The roadmap's answer for ``scene`` (its start, goal, rpy, obstacles, safe distance, points).

    ``resolution`` (m) is the grid step, None for the default. ``rate`` (rad/m) is the largest joint
    move per metre an edge may make. The scene's orientation must be fixed (``goal_rpy`` None or rpy).
    """
    from .planner import _core_scenario

    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a bezga.Robot, got {type(robot).__name__}")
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
    fields = _core.roadmap(robot._core, _core_scenario(scene), h, rate, max_rounds, bool(cache))
    fields["warnings"] = tuple(fields["warnings"])
    return Roadmap(**fields)
