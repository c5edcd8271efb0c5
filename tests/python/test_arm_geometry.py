"""The arm's capsules as bezga.arm_geometry gives them are the ones the core checks: for a URDF arm,
whose links are the capsules of its collision shapes rather than its D-H segments, as for a preset."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import bezga
from bezga.arm_geometry import arm_capsules, capsules_in_link_frames

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
KUKA = bezga.Robot.from_urdf(EXAMPLES / "robots" / "kuka-kr6-r700-sixx.urdf")
PRESET = bezga.Robot.preset("paper-limited")
BOX = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))


def _configurations(robot, count: int, seed: int = 4) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(np.asarray(robot.lower) * 0.8, np.asarray(robot.upper) * 0.8, size=(count, 6))


def _segment_box_distance(a, b, box, samples: int = 4001) -> float:
    """The distance from the segment a-b to the box, by dense sampling (an upper bound, close to it)."""
    t = np.linspace(0.0, 1.0, samples)[:, None]
    points = a + t * (b - a)
    gap = np.maximum(np.maximum(np.asarray(box.min) - points, points - np.asarray(box.max)), 0.0)
    return float(np.linalg.norm(gap, axis=1).min())


def test_the_urdf_arm_has_its_own_capsules():
    assert all(c is not None for c in KUKA._core.link_capsules)  # every link from its collision shapes
    capsules = arm_capsules(KUKA, np.zeros(6))
    assert capsules.ends.shape == (1, 6, 2, 3) and list(capsules.link) == [0, 1, 2, 3, 4, 5]
    np.testing.assert_array_equal(capsules.radius, [c[2] for c in KUKA._core.link_capsules])


@pytest.mark.parametrize("robot", [KUKA, PRESET], ids=["kuka-urdf", "paper-limited"])
def test_the_drawn_capsules_are_the_ones_whose_clearance_the_core_reports(robot):
    q = _configurations(robot, 8)
    capsules = arm_capsules(robot, q)
    core = robot.arm_clearance(q, [BOX])
    for i in range(len(q)):
        drawn = min(
            _segment_box_distance(a, b, BOX) - radius for (a, b), radius in zip(capsules.ends[i], capsules.radius)
        )
        assert drawn == pytest.approx(core[i], abs=2e-4)


@pytest.mark.parametrize("robot", [KUKA, PRESET], ids=["kuka-urdf", "paper-limited"])
def test_the_capsules_in_the_link_frames_move_with_the_frames_onto_the_core_capsules(robot):
    pieces = capsules_in_link_frames(robot)
    q = _configurations(robot, 5)
    world = arm_capsules(robot, q)
    frames = robot.frames(q)
    for i in range(len(q)):
        moved = [
            [(frames[i, link + 1] @ np.append(p, 1.0))[:3] for p in (piece.a, piece.b)]
            for link, link_pieces in enumerate(pieces)
            for piece in link_pieces
        ]
        np.testing.assert_allclose(np.array(moved), world.ends[i], atol=1e-12)
    assert [piece.radius for link in pieces for piece in link] == list(world.radius)
