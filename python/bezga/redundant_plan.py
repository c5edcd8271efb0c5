"""Planning a seven-joint arm: joint 7 as the path's redundancy parameter (docs/redundant-arms.md).

Holding joint 7 at v and asking the tool pose T is asking the six-joint sub-arm (joints 1-6, link 7 at
q7 = 0 part of the flange: ``RedundantRobot.sub_arm()``) for T · Rz(-turn · v), turn = ±1
(``RedundantRobot.sub_arm_turn``). So the seven-joint plan is the sub-arm's plan with the rotation about
the tool axis free over joint 7's limits: the planner's angle curve is the joint-7 profile, continuous
and within the limits by its interval, and the status and reason are the sub-arm plan's (with joint 7's
own step checked against the step limit too).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._arrays import as_int
from .executable import ExecutableReport, default_max_joint_step, report_from_fields
from .obstacles import core_cell
from .planner import Planner, _segments_value
from .result import EXECUTABLE, NOT_FOUND, PlanResult
from .robot import Robot
from .scenario import GAConfig, Scenario, split_obstacles, to_core_ga, to_core_scenario

HELD_JOINT = 6  # joint 7, 0-based
LIMIT_TOLERANCE = 1e-12  # rad, the joint limits' tolerance (robot.hpp, kLimitTolerance)


def _rotations_z(angles: np.ndarray) -> np.ndarray:
    """Rz(angle) for each angle: (n, 3, 3)."""
    c, s = np.cos(angles), np.sin(angles)
    out = np.zeros((len(angles), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1], out[:, 2, 2] = c, -s, s, c, 1.0
    return out


def joint7_turn_interval(lower: float, upper: float, turn: float) -> tuple[float, float]:
    """The rotation about the tool axis that joint 7's limits [lower, upper] allow the sub-arm: the angle is
    -turn · q7. A range wider than a full turn is cut to the full turn about its middle (the scenario's
    freedom spans at most 2π). The core's (redundant_plan.hpp)."""
    return tuple(_core.joint7_turn_interval(float(lower), float(upper), float(turn)))


@dataclass(frozen=True, eq=False)
class RedundantPlanResult:
    """A seven-joint plan: the sub-arm's plan (``plan``, six joints, its rotation about the tool axis the
    joint-7 profile) and what it means for the seven joints.

    ``joints`` (n, 7) rad: joints 1-6 on the executable branch of the sub-arm's analysis (NaN outside its
    stretch), joint 7 the profile; ``redundancy`` (n,) joint 7's angle at each point; ``orientations``
    (n, 3, 3) the seven-joint arm's tool rotation (the task's: the scenario's, tilted within its
    tolerance). ``status``, ``reason`` and ``warnings`` are the sub-arm plan's, except that an
    executable sub-arm plan whose joint 7 steps more than ``max_joint_step`` between two points is
    "not-found" with that step as its reason.
    """

    plan: PlanResult = field(repr=False)
    sub_arm: Robot = field(repr=False)
    analysis: ExecutableReport = field(repr=False)
    joints: np.ndarray = field(repr=False)
    redundancy: np.ndarray = field(repr=False)
    orientations: np.ndarray = field(repr=False)
    max_joint_step: float
    largest_redundancy_step: float
    status: str
    reason: str
    warnings: tuple[str, ...] = ()

    @property
    def executable(self) -> bool:
        return self.status == EXECUTABLE

    @property
    def path(self) -> np.ndarray:
        return self.plan.path

    def trajectory(
        self,
        robot,
        max_velocity=None,
        max_acceleration=None,
        max_tool_speed=None,
        rate=250,
        *,
        unsafe_ok: bool = False,
    ):
        """The time-optimal seven-joint trajectory (bezga.Trajectory, q (K + 1, 7)) along ``joints``, the
        arm ``robot`` (the bezga.RedundantRobot planned) under its own joint limits unless given (7 each)
        and ``rate``, as PlanResult.trajectory and bezga.time_parameterize.

        ValueError naming the status and the reason unless ``status == "executable"`` (a joint-7 step
        over the limit included). ``unsafe_ok=True`` (for studies) returns one for any plan whose joints
        1-6 one IK branch covers; the trajectory then says so (``Trajectory.unsafe``, ``.status``,
        ``.reason``).
        """
        from .redundant_robot import RedundantRobot
        from .trajectory import executable_joint_path, time_parameterize

        if not isinstance(unsafe_ok, bool):
            raise TypeError(f"unsafe_ok must be True or False, got {unsafe_ok!r}")
        if not isinstance(robot, RedundantRobot):
            raise TypeError(
                f"robot must be the bezga.RedundantRobot that was planned (seven joints), got {type(robot).__name__}"
            )
        if self.status != EXECUTABLE and not unsafe_ok:
            raise ValueError(
                f"no trajectory for a path whose status is {self.status!r}: {self.reason} "
                f"(a controller must not run it; trajectory(..., unsafe_ok=True) returns one for a study)"
            )
        executable_joint_path(self.analysis)  # ValueError unless one branch covers joints 1-6 from A to B
        traj = time_parameterize(
            robot,
            self.joints,
            max_velocity=max_velocity,
            max_acceleration=max_acceleration,
            max_tool_speed=max_tool_speed,
            rate=rate,
        )
        return traj.marked(self.status, self.reason)

    def summary(self) -> str:
        q7 = self.redundancy
        line = f"{self.status}: {self.reason}" if self.reason else self.status
        if len(q7) and np.all(np.isfinite(q7)):
            line += f"; joint 7 from {q7[0]:.4f} to {q7[-1]:.4f} rad, within [{q7.min():.4f}, {q7.max():.4f}]"
        return line


def plan_redundant(
    robot,
    scenario: Scenario,
    ga: GAConfig | None = None,
    order: int = 3,
    segments: int | str = "auto",
    *,
    progress=None,
    cancel: _core.CancelFlag | None = None,
) -> RedundantPlanResult:
    """Plan a seven-joint arm of the joint kind (the Panda): ``RedundantRobot.plan``. ``cancel``: a flag
    that stops the GA when set from another thread (the result's ``plan.interrupted``), as bezga batch
    stops its running plans."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a bezga.Scenario, got {type(scenario).__name__}")
    _refuse_free_rotation(scenario)
    sub = Robot(robot._core.sub_arm())  # ValueError in words when the arm has no sub-arm
    ga = GAConfig() if ga is None else ga
    if not isinstance(ga, GAConfig):
        raise TypeError(f"ga must be a bezga.GAConfig, got {type(ga).__name__}")
    order = as_int(order, "order")
    if not 1 <= order <= 10:
        raise ValueError(f"order must be between 1 and 10, got {order}")
    segments = _segments_value(segments)
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be callable, got {type(progress).__name__}")
    turn = float(robot._core.sub_arm_turn())
    interval = joint7_turn_interval(robot.lower[HELD_JOINT], robot.upper[HELD_JOINT], turn)
    planned_scenario = dataclasses.replace(scenario, free_axis_rotation=interval)
    # The core plans the sub-arm, derives the seven joints and decides the status
    # (cpp/include/bezga/planning/redundant_plan.hpp).
    fields, pending = _core.plan_redundant(
        robot._core,
        to_core_scenario(scenario),
        to_core_ga(ga),
        order,
        segments,
        progress,
        _core.CancelFlag() if cancel is None else cancel,
    )
    plan = PlanResult.from_core(fields["plan"], planned_scenario)
    boxes, shapes = split_obstacles(scenario.obstacles)
    cell = core_cell(shapes, scenario.safe_distance) if shapes else None
    result = RedundantPlanResult(
        plan=plan,
        sub_arm=sub,
        analysis=report_from_fields(fields["analysis"], plan.path, boxes, cell, scenario.safe_distance),
        joints=fields["joints"],
        redundancy=fields["redundancy"],
        orientations=fields["orientations"],
        max_joint_step=float(fields["max_joint_step"]),
        largest_redundancy_step=float(fields["largest_redundancy_step"]),
        status=str(fields["status"]),
        reason=str(fields["reason"]),
        warnings=tuple(fields["warnings"]),
    )
    if pending is not None:
        pending.partial_result = result  # the generations done, for the caller
        raise pending
    return result


def check_redundant_plan(robot, scenario: Scenario, ga: GAConfig | None = None) -> None:
    """The refusals RedundantRobot.plan would raise before planning (its scenario's own free rotation, the
    sub-arm's, start and goal within reach and limits), raised now: ValueError or TypeError."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a bezga.Scenario, got {type(scenario).__name__}")
    _refuse_free_rotation(scenario)
    sub = Robot(robot._core.sub_arm())
    interval = joint7_turn_interval(robot.lower[HELD_JOINT], robot.upper[HELD_JOINT], float(robot._core.sub_arm_turn()))
    Planner(sub, dataclasses.replace(scenario, free_axis_rotation=interval), ga)


def _refuse_free_rotation(scenario: Scenario) -> None:
    if scenario.free_axis_rotation is not None:
        raise ValueError(
            "scenario.free_axis_rotation must be None for a seven-joint plan: joint 7 turns the tool about its "
            f"axis and its limits are the freedom, got {scenario.free_axis_rotation!r}"
        )


def _seven_joint_result(robot, sub: Robot, turn: float, result: PlanResult) -> RedundantPlanResult:
    """The seven-joint result of a sub-arm plan, in NumPy: the core's redundant_result worked out again
    (the tests compare the two, and try plans the planner would not return)."""
    n = len(result.path)
    angle = result.freedom[:, 0] if len(result.freedom) else np.zeros(n)
    # The angle curve's control points lie in the interval; its samples may pass an end by the
    # rounding of the Bézier sum (a few ulps), which the limits' own tolerance takes back.
    lower, upper = robot.lower[HELD_JOINT], robot.upper[HELD_JOINT]
    q7 = -turn * np.asarray(angle, dtype=float)
    q7 = np.where(np.abs(np.clip(q7, lower, upper) - q7) <= LIMIT_TOLERANCE, np.clip(q7, lower, upper), q7)
    report = result.analyse(sub)
    six = report.joint_angles if report.joint_angles is not None else np.full((n, 6), np.nan)
    joints = np.column_stack([six, q7])
    rotations = result.orientations if len(result.orientations) else np.repeat(np.eye(3)[None], n, axis=0)
    orientations = rotations @ _rotations_z(turn * q7)
    limit = default_max_joint_step(n)
    steps = np.abs(np.diff(q7))
    largest = float(steps.max()) if len(steps) else 0.0
    status, reason = result.status, result.reason
    if status == EXECUTABLE and largest > limit:
        at = int(np.argmax(steps))
        status = NOT_FOUND
        reason = f"joint 7 moves {largest:.4g} rad between points {at} and {at + 1}, more than the step limit {limit:.4g} rad"
    return RedundantPlanResult(
        plan=result,
        sub_arm=sub,
        analysis=report,
        joints=joints,
        redundancy=q7,
        orientations=orientations,
        max_joint_step=limit,
        largest_redundancy_step=largest,
        status=status,
        reason=reason,
        warnings=tuple(result.warnings),
    )


__all__ = ["RedundantPlanResult", "joint7_turn_interval", "plan_redundant"]
