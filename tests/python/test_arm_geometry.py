"""The arm as logs and videos draw it is the arm the core checks: for a URDF arm, whose links are the
capsules of its collision shapes rather than its D-H segments, as for a preset."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

import bezga
from bezga.arm_geometry import arm_capsules, capsules_in_link_frames
from bezga.io.log import write_log
from bezga.viz import animate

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


@pytest.fixture(scope="module")
def kuka_log(tmp_path_factory):
    scenario = bezga.Scenario(start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), rpy=(np.pi, 0.0, 0.0), points=50)
    ga = bezga.GAConfig(population=10, generations=2, seed=0)
    result = bezga.Planner(KUKA, scenario, ga).straight_line()
    q = _configurations(KUKA, 2)
    trajectory = bezga.time_parameterize(KUKA, np.linspace(q[0], q[1], 20), rate=20)
    path = tmp_path_factory.mktemp("kuka") / "kuka.mcap"
    write_log(path, result, robot=KUKA, scenario=scenario, ga=ga, trajectory=trajectory)
    return path, trajectory


def test_the_log_draws_the_urdf_arm_with_the_core_capsules(kuka_log):
    path, _ = kuka_log
    with open(path, "rb") as stream:
        (links,) = [json.loads(m.data) for _, c, m in make_reader(stream).iter_messages() if c.topic == "/arm/links"]
    entities = {e["id"]: e for e in links["entities"]}
    for i, link_pieces in enumerate(capsules_in_link_frames(KUKA), start=1):
        (piece,) = link_pieces
        spheres = entities[f"link{i}"]["spheres"]
        centres = [[s["pose"]["position"][k] for k in "xyz"] for s in spheres]
        np.testing.assert_allclose(centres, [piece.a, piece.b], atol=1e-12)
        assert all(s["size"]["x"] == pytest.approx(2 * piece.radius) for s in spheres)


def test_the_video_draws_the_urdf_arm_with_the_core_capsules(kuka_log, tmp_path, monkeypatch):
    path, trajectory = kuka_log
    drawn = []
    surface = animate._capsule_surface
    monkeypatch.setattr(animate, "_capsule_surface", lambda a, b, r: drawn.append((a, b, r)) or surface(a, b, r))
    _, frames = animate.animate_log(path, tmp_path / "kuka.gif", fps=2)
    assert len(drawn) == 6 * frames
    first = arm_capsules(KUKA, trajectory.q[0])
    np.testing.assert_allclose([(a, b) for a, b, _ in drawn[:6]], first.ends[0], atol=1e-12)
    assert [r for _, _, r in drawn[:6]] == list(first.radius)
