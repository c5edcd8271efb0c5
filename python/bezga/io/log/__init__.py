"""MCAP logs of planning runs: one file per run, JSON messages under the schemas pinned in ``schemas/``.

Channels, in the order they are written:

- ``/config`` (``bezga.Config``): robot table, scenario, GA settings, bezga version, the caller's ``extra``.
- ``/scene`` (``foxglove.SceneUpdate``, the official schema copied verbatim from foxglove-sdk): the path
  as a line (cyan, red where no configuration exists), control points as spheres, the control polygon,
  each box as a cube and its safe-distance inflation as a translucent cube. Foxglove's 3D panel shows it.
- ``/generation`` (``bezga.Generation``): one message per generation, best and mean fitness.
- ``/result`` (``bezga.Result``): every field of :class:`bezga.PlanResult`, arrays with dtype and shape, and
  the plan's ``status`` ("executable", "infeasible" or "not-found"), ``reason`` and ``warnings`` as the
  result gives them; ``run`` says whether the run completed ("complete") or was "interrupted".

With a trajectory (``write_log(..., trajectory=traj)``, bezga.Trajectory), the arm moves on the
trajectory's time axis: the trajectory starts at log time T0 (1 ms after ``/result``) and the
sample at trajectory time t is logged at T0 + t (nanoseconds; header timestamps equal log times):

- ``/trajectory`` (``bezga.Trajectory``, at T0): the samples t, q, qd, qdd, tool_speed, s (arrays as
  in ``/result``), the rate, durations and the limits used: what ``read_trajectory`` gives back exactly.
- ``/arm/links`` (``foxglove.SceneUpdate``, at T0): one entity per link, ``link1`` .. ``link6``, fixed
  in its own frame ``link<i>`` (frame_locked), so it moves with the transforms below: the link's own
  collision mesh as a triangle list when the robot has one (link 6 with the tool's; metadata
  geometry=mesh), else its capsules as the core checks them (bezga.arm_geometry; each a cylinder
  with a sphere at either end, a line where the radius is 0).
- ``/arm/transforms`` (``foxglove.FrameTransforms``, one per sample; see below for long ones): the chain base -> link1 ->
  ... -> link6 -> tool, each transform the child's D-H frame in its parent's (Robot.frames:
  frame i = link<i>; tool = the fk pose, frame 6 for the presets). All pinned from foxglove-sdk.
- ``/arm/joints`` (``foxglove.JointStates``, one per sample): joint1 .. joint6 with position (rad),
  velocity (rad/s) and acceleration (rad/s²).

A seven-joint arm's log (``write_log(..., trajectory=traj, seven_joint_arm=arm)``: the run's robot is
the arm's six-joint sub-arm, ``arm`` the ``bezga.RedundantRobot``) draws the seven-joint arm the same
way: ``/arm/links`` holds ``link1`` .. ``link7`` (links 1-6 the sub-arm's meshes or capsules, link 7,
which the core does not check, its D-H segments as a line), ``/arm/transforms`` the chain base ->
link1 -> ... -> link7 -> tool (``RedundantRobot.frames`` and ``fk``) and ``/arm/joints`` joint1 .. joint7.

A log must fit its budget (``LOG_BUDGET_BYTES``). The arm channels take about
``ARM_BYTES_PER_SAMPLE`` per sample, so a trajectory too long for half the budget has its arm drawn
at every k-th sample (``arm_stride``; the last one always included), while ``/trajectory`` still holds
every sample; a trajectory whose samples alone would not fit is refused with a ValueError before
anything is written.

The metadata record ``bezga`` holds ``run`` ("complete" or "interrupted"), the plan's ``status`` and the log
format ("2"; format 1 logs said ``status`` for what is now ``run``, and are read as such).
JSON has no NaN: a NaN float is written as null and the infinities as "Infinity" / "-Infinity".

The modules, one job each: ``format`` (channels, schemas, the budget), ``codec`` (values as JSON),
``foxglove`` (the Foxglove messages), ``writer``, ``records`` (an MCAP file's records within the
budget), ``reader`` and ``summary`` (``bezga show``).
"""

from ...arm_geometry import link_capsules_in_frames
from .format import (
    ARM_BYTES_PER_SAMPLE,
    ARM_FRAMES,
    CHANNELS,
    CONFIG_MAX_BYTES,
    FORMAT,
    FRAME,
    LOG_BUDGET_BYTES,
    LOG_BYTES_PER_POINT,
    SEVEN_JOINT_ARM_FRAMES,
    TRAJECTORY_BYTES_PER_SAMPLE,
    TRAJECTORY_CHANNELS,
    TRAJECTORY_MAX_BYTES,
    arm_stride,
    check_loggable,
    max_logged_points,
    result_max_bytes,
    schema_text,
)
from .foxglove import LABEL_COLOR
from .reader import LogBundle, read_log, read_log_bundle, read_trajectory
from .summary import summarise_log
from .writer import encode_log, write_log

__all__ = [
    "ARM_BYTES_PER_SAMPLE",
    "ARM_FRAMES",
    "CHANNELS",
    "CONFIG_MAX_BYTES",
    "FORMAT",
    "FRAME",
    "LABEL_COLOR",
    "LOG_BUDGET_BYTES",
    "LOG_BYTES_PER_POINT",
    "SEVEN_JOINT_ARM_FRAMES",
    "TRAJECTORY_BYTES_PER_SAMPLE",
    "TRAJECTORY_CHANNELS",
    "TRAJECTORY_MAX_BYTES",
    "LogBundle",
    "arm_stride",
    "check_loggable",
    "encode_log",
    "link_capsules_in_frames",
    "max_logged_points",
    "read_log",
    "read_log_bundle",
    "read_trajectory",
    "result_max_bytes",
    "schema_text",
    "summarise_log",
    "write_log",
]
