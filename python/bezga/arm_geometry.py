"""The arm's link capsules exactly as the core checks them (capsules.hpp), for whatever draws the arm:
a log's ``/arm/links`` (each capsule fixed in its link's own frame) and ``bezga animate`` (in the world).
A seven-joint arm's links are its sub-arm's (links 1-6, ``RedundantRobot.sub_arm``) and link 7, which
the core does not check (it counts with the tool): ``seven_joint_capsules_in_link_frames``.

The core decides the shapes: a link whose robot description gives geometry (a URDF's collision
shapes, ``Robot.link_capsules``) is its one bounding capsule; any other link is its D-H segments with
the link's radius (``Robot.link_radii``). Nothing here re-derives them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import _core
from ._arrays import as_float_array
from .robot import Robot

__all__ = [
    "ArmCapsules",
    "LinkPiece",
    "arm_capsules",
    "capsules_in_link_frames",
    "link_capsules_in_frames",
    "seven_joint_capsules_in_link_frames",
]


@dataclass(frozen=True)
class ArmCapsules:
    """The capsules of a batch of configurations, in the world frame."""

    ends: np.ndarray  # (N, k, 2, 3): capsule c of configuration i runs ends[i, c, 0] -> ends[i, c, 1]
    radius: np.ndarray  # (k,) m; 0 is a line (or a point)
    link: np.ndarray  # (k,) int: 0..5 for links 1..6, in chain order


class LinkPiece(NamedTuple):
    """One capsule of a link, in that link's own D-H frame."""

    a: np.ndarray  # (3,)
    b: np.ndarray  # (3,)
    radius: float


def arm_capsules(robot: Robot, q) -> ArmCapsules:
    """The core's capsules for joint vectors ``q``, (N, 6) or one (6,) (then N = 1)."""
    array, _ = as_float_array(q, "q", (6,))
    ends, radius, link = _core.arm_capsules(robot._core, array)
    return ArmCapsules(ends=ends, radius=radius, link=link)


def capsules_in_link_frames(robot: Robot) -> list[list[LinkPiece]]:
    """Each link's capsules in its own frame i (link i is carried by frame i, ``Robot.frames``): fixed
    there whatever the joint angles, so a viewer can draw them once and move them with the frames."""
    capsules = arm_capsules(robot, np.zeros(6))
    frames = robot.frames(np.zeros(6))
    pieces: list[list[LinkPiece]] = [[] for _ in range(6)]
    for (a, b), radius, link in zip(capsules.ends[0], capsules.radius, capsules.link):
        back = np.linalg.inv(frames[link + 1])
        local = [(back @ np.append(p, 1.0))[:3] for p in (a, b)]
        pieces[int(link)].append(LinkPiece(local[0], local[1], float(radius)))
    return pieces


def seven_joint_capsules_in_link_frames(arm) -> list[list[LinkPiece]]:
    """A seven-joint arm's (``bezga.RedundantRobot``) links in its own frames 1..7 (``RedundantRobot.frames``):
    links 1-6 are its sub-arm's capsules as the core checks them (the sub-arm's frames 1-6 are the arm's,
    so the pieces are the same), and link 7 the D-H polyline o_6 -> o_6 + d_7 z_6 -> o_7 with radius 0
    (a line: the core checks no capsule of link 7; give the tool geometry to cover it)."""
    pieces = capsules_in_link_frames(arm.sub_arm())
    frames = arm.frames(np.zeros(7))
    back = np.linalg.inv(frames[7])
    o6, z6, o7 = frames[6][:3, 3], frames[6][:3, 2], frames[7][:3, 3]
    a, b, c = ((back @ np.append(p, 1.0))[:3] for p in (o6, o6 + arm.d[6] * z6, o7))
    # As capsules.hpp: a segment of zero length in the table is left out; with neither, a point at o_6.
    segments = [(a, b)] * (arm.d[6] != 0) + [(b, c)] * (arm.a[6] != 0) or [(a, a)]
    return pieces + [[LinkPiece(a, b, 0.0) for a, b in segments]]


def link_capsules_in_frames(robot: Robot) -> list[list[tuple[np.ndarray, np.ndarray]]]:
    """The segment ends (a, b) of ``capsules_in_link_frames``, without their radii."""
    return [[(piece.a, piece.b) for piece in link] for link in capsules_in_link_frames(robot)]
