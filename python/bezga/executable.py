"""Can the arm follow a path in one continuous joint motion? The executable-path analysis.

    >>> report = bezga.analyse_path(robot, result.path, obstacles=scene.obstacles)
    >>> report.executable, report.best_branch_name, report.arm_clearance

Definitions (the C++ header cpp/include/bezga/analysis/executable.hpp has them in full):

- Branch continuity: for each of the eight IK branches, walk the path solving the branch at each
  point with the previous point's angles as the reference (2π alternatives within limits nearest
  the previous angle; free angles at singular poses from it). A stretch breaks where the branch
  is invalid or some joint moves more than ``max_joint_step`` between neighbours (default
  0.02 rad at 1000 points, 0.02 * 999 / (n - 1) in general).
- Wrist crossing (on by default): where a branch would break but its wrist partner continues within
  the step limit, the stretch goes on on the partner: θ5 passing through 0 with θ4 and θ6 continuous (with the paper arm at R = I, θ4 sits at exactly 0 or
  π, and every path that changes the sign of θ5 does this); a real flip still breaks on the step limit.
- Coverage = points in a branch's longest stretch / n; executable = some branch covers A to B.
  The best branch has the highest coverage, ties to the smaller joint-space length.
- Singularity margins along the best stretch: wrist |sin θ5|; elbow, how far (m) the
  shoulder-to-wrist-centre distance is from fully stretched or folded; shoulder, the wrist
  centre's distance (m) from the base axis (less the lateral shoulder offset |d2 + d3|).
- Whole-arm clearance along the best stretch: the links as capsules (``Robot.link_radii``)
  against every box with FCL; negative = penetrating.
- Orientation: the slerp from R(rpy) at A to R(goal_rpy) at B, point i at s = i / (n - 1).
- Between the samples: a controller moving linearly in joint space from point i's
  angles to point i + 1's must keep the tool within ``position_precision`` (default 1 mm) and
  ``orientation_precision`` (default 0.5°) of the chord between the two points and the slerp
  between their orientations: checked at the joint-space midpoint (MoveIt's test) and the
  quarters, bisected further where the midpoint does not bound the deviation (at most 6 levels;
  still unresolved there = a failure). ``executable`` requires it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._arrays import as_float, as_float_array, as_vector
from .obstacles import core_cell
from .robot import BRANCHES, Robot, rotation_from_rpy
from .scenario import split_obstacles

__all__ = ["ExecutableReport", "analyse_path", "default_max_joint_step"]


def default_max_joint_step(points: int) -> float:
    """The default joint step limit (rad) for a path of ``points`` points: 0.02 * 999 / (points - 1)."""
    return float(_core.default_max_joint_step(int(points)))


WRIST_SINGULAR = float(_core.DEFAULT_MIN_WRIST_MARGIN)
"""A wrist margin |sin θ5| below this (5e-4: θ5 within 0.03° of 0; it prints as 0.000) counts as a singularity
crossing; it is also the default Scenario.min_wrist_margin, so no result whose path crosses one is "executable"."""


@dataclass(frozen=True, eq=False)
class ExecutableReport:
    """The executable-path analysis of one path. Point indices are 0-based; -1 where there is none."""

    executable: bool  # some branch covers the path from A to B without a break
    best_branch: int  # 0..7 (bezga.BRANCHES order), -1 when no branch is valid anywhere
    coverage: float  # of the best branch, in [0, 1]
    branch_coverage: np.ndarray = field(repr=False)  # (8,)
    stretch: tuple[int, int] = (-1, -1)  # the best branch's stretch, (first, last) inclusive
    joint_angles: np.ndarray | None = field(repr=False, default=None)  # (n, 6) rad along the best branch, NaN outside
    largest_step: float = 0.0  # rad, within the stretch
    largest_step_per_joint: np.ndarray | None = field(repr=False, default=None)  # (6,)
    joint_length: float = 0.0  # rad, sum of |Δq| within the stretch
    cartesian_length: float = 0.0  # m, of the whole path
    max_joint_step: float = 0.0  # rad, the limit used
    wrist_margin: float = math.nan  # |sin θ5|, minimum along the stretch
    wrist_margin_index: int = -1
    elbow_margin: float = math.nan  # m
    elbow_margin_index: int = -1
    shoulder_margin: float = math.nan  # m
    shoulder_margin_index: int = -1
    arm_clearance: float = math.inf  # m, FCL, minimum along the stretch; inf without boxes
    arm_clearance_index: int = -1
    arm_clearance_link: int = -1  # 0..5 = link 1..6
    arm_clearance_box: int = -1
    # (n,) m per point, NaN outside the stretch: exact with clearance_per_point, else a lower bound
    # of each point's clearance, exact at arm_clearance_index
    clearance: np.ndarray | None = field(repr=False, default=None)
    # With meshes arm_clearance is the exact mesh distance and this the link capsules' beside it
    # (cpp/include/bezga/collision/mesh_distance.hpp); without, the same number.
    capsule_clearance: float = math.inf
    exact_queries: int = 0  # exact distance queries the clearance search made (0 with clearance_per_point)
    self_collision_index: int = -1  # the first point of the stretch where two parts collide, -1 when none
    self_collision_first: int = -1  # its parts: 0..5 = link 1..6, 6 = the tool mesh
    self_collision_second: int = -1
    position_precision: float = 1e-3  # m, the limit used between samples
    orientation_precision: float = math.radians(0.5)  # rad
    position_deviation: float = 0.0  # m, the largest found between samples of the stretch
    position_deviation_index: int = -1  # the segment: between this point and the next (-1: none)
    orientation_deviation: float = 0.0  # rad
    orientation_deviation_index: int = -1
    unresolved_index: int = -1  # first segment still unresolved after 6 levels of bisection
    deviation_evaluations: int = (
        0  # tool poses evaluated between samples (3 per segment whose midpoint passes, or more)
    )
    within_precision: bool = True  # every segment of the stretch passed
    # Clearance and self-collision certified between the samples by conservative advancement (the
    # C++ header cpp/include/bezga/analysis/between_samples.hpp), on a stretch from A to B within precision:
    between_checked: bool = False  # the certificate ran
    between_threshold: float = 0.0  # m, the clearance certified (safe_distance)
    between_segments: int = 0
    between_bisected_segments: int = 0  # segments that needed a measurement between their samples
    between_exact_queries: int = 0
    between_clearance_bound: float = math.inf  # m, the smallest certified bound between samples
    between_self_distance_bound: float = math.inf  # m, the same for the self-collision pairs
    between_clearance_failure: str = "none"  # "none", "violated" (measured below) or "unresolved"
    between_clearance_index: int = -1  # the first segment not certified: between this point and the next
    between_clearance_part: int = -1  # 0..5 = link 1..6, 6 = the tool mesh
    between_clearance_box: int = -1
    between_clearance_found: float = math.nan  # m, the smallest exact distance measured between its samples
    between_self_failure: str = "none"
    between_self_index: int = -1
    between_self_first: int = -1
    between_self_second: int = -1
    between_self_found: float = math.nan
    safe_distance: float = 0.05  # the δ that `collision_free` is judged against
    tool_clearance: float = math.inf  # m, the tool point's smallest distance to the boxes along the whole path

    @property
    def verdict(self) -> str:
        """ "yes" only when executable with the tool at least δ from every box and no link penetrating one;
        "executable, colliding (...)" when executable but not that; else "no"."""
        if not self.executable:
            return "no"
        if self.self_collision_index >= 0:
            return f"executable, self-colliding (at point {self.self_collision_index})"
        if self.between_self_index >= 0:
            i = self.between_self_index
            return f"executable, self-colliding or not certified apart (between points {i}-{i + 1})"
        if self.tool_clearance >= self.safe_distance and not self.arm_clearance <= 0:
            return "yes"
        return f"executable, colliding (tool {self.tool_clearance:.3f} m, arm {self.arm_clearance:.3f} m)"

    @property
    def best_branch_name(self) -> str:
        return BRANCHES[self.best_branch] if self.best_branch >= 0 else "none"

    @property
    def crosses_wrist_singularity(self) -> bool:
        """The best stretch passes (within WRIST_SINGULAR of) sin θ5 = 0, where θ4 and θ6 are not
        determined: a controller may have to spin the wrist there, however smooth the path looks."""
        return self.best_branch >= 0 and self.wrist_margin < WRIST_SINGULAR

    @property
    def collision_free(self) -> bool:
        """The whole arm keeps at least ``safe_distance`` from every box along the best stretch."""
        return self.best_branch >= 0 and self.arm_clearance >= self.safe_distance

    def summary(self) -> str:
        first, last = self.stretch
        if self.best_branch < 0:
            points = 0 if self.clearance is None else len(self.clearance)
            return f"not executable: no IK branch is valid at any point ({points} points)"
        if self.executable:
            head = "executable"
        elif self.coverage == 1:
            head = "not executable: " + (
                "the joint interpolation leaves the path between samples"
                if self.unresolved_index < 0
                else f"the deviation between points {self.unresolved_index} and "
                f"{self.unresolved_index + 1} is unresolved after 6 bisections"
            )
        else:
            head = f"not executable: best stretch {first}..{last}"
        clearance = (
            "no obstacles"
            if math.isinf(self.arm_clearance)
            else f"arm clearance {self.arm_clearance:.4f} m (point {self.arm_clearance_index}, "
            f"link {self.arm_clearance_link + 1}, box {self.arm_clearance_box})"
        )
        return (
            f"{head}; branch {self.best_branch_name}, coverage {self.coverage:.3f}, largest step "
            f"{self.largest_step:.4f} rad (limit {self.max_joint_step:.4f}), joint length {self.joint_length:.3f} rad, "
            f"path {self.cartesian_length:.3f} m; between samples {self.deviation_text()}; margins wrist {self.wrist_margin:.3f}"
            f"{' (crosses a wrist singularity)' if self.crosses_wrist_singularity else ''}, elbow "
            f"{self.elbow_margin:.3f} m, shoulder {self.shoulder_margin:.3f} m; {clearance}"
            f"{'; ' + self.certificate_text() if self.between_checked else ''}"
        )

    def certificate_text(self) -> str:
        """What the certificate between samples found: certified bounds, or the first segment it fails."""

        def part(index: int) -> str:
            return "the tool" if index == 6 else f"link {index + 1}"

        words = []
        if self.between_self_index >= 0:
            i = self.between_self_index
            pair = f"{part(self.between_self_first)} and {part(self.between_self_second)}"
            words.append(
                f"{pair} collide between points {i}-{i + 1}"
                if self.between_self_failure == "violated"
                else f"{pair} not certified apart between points {i}-{i + 1}"
            )
        if self.between_clearance_index >= 0:
            i = self.between_clearance_index
            words.append(
                f"{part(self.between_clearance_part)} within {self.between_clearance_found:.4f} m of obstacle "
                f"{self.between_clearance_box} between points {i}-{i + 1}"
                if self.between_clearance_failure == "violated"
                else f"clearance of {part(self.between_clearance_part)} not certified above "
                f"{self.between_threshold:g} m between points {i}-{i + 1}"
            )
        if not words:
            bound = (
                ""
                if math.isinf(self.between_clearance_bound)
                else f"clearance >= {self.between_clearance_bound:.4f} m, "
            )
            words.append(
                f"certified between samples ({bound}{self.between_bisected_segments} of "
                f"{self.between_segments} segments bisected)"
            )
        return "; ".join(words)

    def deviation_text(self) -> str:
        """The largest deviation between samples against the precision, with where it is."""

        def at(index: int) -> str:
            return f"points {index}-{index + 1}, " if index >= 0 else ""

        return (
            f"largest deviation {self.position_deviation * 1000:.3g} mm ({at(self.position_deviation_index)}"
            f"limit {self.position_precision * 1000:.3g} mm) and {math.degrees(self.orientation_deviation):.3g}° "
            f"({at(self.orientation_deviation_index)}limit {math.degrees(self.orientation_precision):.3g}°)"
        )

    def __eq__(self, other) -> bool:
        if not isinstance(other, ExecutableReport):
            return NotImplemented
        for name in self.__dataclass_fields__:
            a, b = getattr(self, name), getattr(other, name)
            if isinstance(a, np.ndarray):
                if not np.array_equal(a, b, equal_nan=True):
                    return False
            elif a != b and not (isinstance(a, float) and math.isnan(a) and math.isnan(b)):
                return False
        return True


def analyse_path(
    robot: Robot,
    points,
    *,
    rpy=(0.0, 0.0, 0.0),
    goal_rpy=None,
    orientations=None,
    obstacles=(),
    safe_distance: float = 0.05,
    max_joint_step: float | None = None,
    wrist_crossing: bool = True,
    position_precision: float = 1e-3,
    orientation_precision: float = math.radians(0.5),
    clearance_per_point: bool = True,
    certify_between_samples: bool = True,
) -> ExecutableReport:
    """The executable-path analysis of ``points`` (n, 3), n >= 2, for ``robot``.

    ``rpy``/``goal_rpy`` give the tool orientation at A and B (``goal_rpy=None``: the same as ``rpy``);
    ``orientations`` (n, 3, 3), when given, is the tool rotation at every point instead (a result's
    ``orientations`` under orientation freedom; rpy and goal_rpy are then not used);
    ``obstacles`` are bezga.Box and shapes (bezga.Sphere, Cylinder, Mesh, PointCloud; measured exactly
    with FCL); ``max_joint_step`` (rad) ``None`` means the default for n points.
    ``wrist_crossing`` lets a branch's stretch continue on its wrist partner where θ5 passes
    through 0 with θ4 and θ6 continuous (one smooth joint motion); False = the strict per-branch rule.
    ``position_precision`` (m) and ``orientation_precision`` (rad) bound the tool's deviation between
    samples under joint-space interpolation (the module docstring); finite and > 0.
    ``clearance_per_point`` False measures only the smallest clearance exactly (what a result's status is
    decided on: the same ``arm_clearance``, its point, link and obstacle, and ``capsule_clearance``), leaving
    out the pieces and points whose bounds show they cannot be the smallest; ``clearance`` then holds a
    lower bound per point.
    ``certify_between_samples`` (on a stretch from A to B within precision) certifies the clearance
    (against ``safe_distance``) and the self-collision pairs between the samples too, by conservative
    advancement: the ``between_*`` fields; False measures them at the samples only.
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be a bezga.Robot, got {type(robot).__name__}")
    path, batched = as_float_array(points, "points", (3,))
    if not batched or len(path) < 2:
        raise ValueError(f"points must have shape (n, 3) with n >= 2, got {np.shape(points)}")
    start = rotation_from_rpy(as_vector(rpy, "rpy", 3))
    goal = start if goal_rpy is None else rotation_from_rpy(as_vector(goal_rpy, "goal_rpy", 3))
    boxes, shapes = split_obstacles(obstacles)
    safe_distance = as_float(safe_distance, "safe_distance")
    if safe_distance < 0:
        raise ValueError(f"safe_distance must be at least 0, got {safe_distance:g}")
    step = 0.0
    if max_joint_step is not None:
        step = as_float(max_joint_step, "max_joint_step")
        if step <= 0:
            raise ValueError(f"max_joint_step must be positive (or None for the default), got {step:g}")
    precisions = []
    for name, value in (("position_precision", position_precision), ("orientation_precision", orientation_precision)):
        value = as_float(value, name)
        if value <= 0:
            raise ValueError(f"{name} must be finite and > 0, got {value:g}")
        precisions.append(value)
    for name, flag in (
        ("wrist_crossing", wrist_crossing),
        ("clearance_per_point", clearance_per_point),
        ("certify_between_samples", certify_between_samples),
    ):
        if not isinstance(flag, bool):
            raise TypeError(f"{name} must be True or False, got {flag!r}")
    core_boxes = [_core.Box(b.min, b.max) for b in boxes]
    cell = core_cell(shapes, safe_distance) if shapes else None
    if orientations is not None:
        rotations = np.ascontiguousarray(orientations, dtype=np.float64)
        if rotations.shape != (len(path), 3, 3):
            raise ValueError(f"orientations must have shape ({len(path)}, 3, 3), got {np.shape(orientations)}")
        fields = _core.analyse_path_along(
            robot._core,
            path,
            rotations,
            core_boxes,
            step,
            wrist_crossing,
            precisions[0],
            precisions[1],
            cell,
            clearance_per_point,
            safe_distance,
            certify_between_samples,
        )
    else:
        fields = _core.analyse_path(
            robot._core,
            path,
            start,
            goal,
            core_boxes,
            step,
            wrist_crossing,
            precisions[0],
            precisions[1],
            cell,
            clearance_per_point,
            safe_distance,
            certify_between_samples,
        )
    return report_from_fields(fields, path, boxes, cell, safe_distance)


def report_from_fields(fields: dict, path: np.ndarray, boxes, cell, safe_distance: float) -> ExecutableReport:
    """The ExecutableReport of the core's analysis fields (``_core.analyse_path``'s dict) for ``path``
    with these boxes and cell (or None): the tool point's own clearance added."""
    fields = dict(fields)
    fields["stretch"] = tuple(int(i) for i in fields["stretch"])
    tool = math.inf
    for b in boxes:  # the seed's own criterion, the tool point's Euclidean distance (closed form)
        gap = np.maximum(np.maximum(np.asarray(b.min) - path, path - np.asarray(b.max)), 0.0)
        tool = min(tool, float(np.sqrt((gap * gap).sum(axis=1)).min()))
    if cell is not None:  # exact (FCL)
        tool = min(tool, float(cell.point_distance(np.ascontiguousarray(path))[0].min()))
    return ExecutableReport(safe_distance=safe_distance, tool_clearance=tool, **fields)
