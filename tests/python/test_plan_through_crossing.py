"""plan() through the wrist singularity: the roadmap's polyline itself as the answer when no curve
or C2 chain near it is executable (docs/roadmap.md, "Through the wrist singularity")."""

import math
import re

import numpy as np
import pytest

import bezga

SIDEWAYS = (0.0, math.pi / 2, 0.0)  # the tool's z axis along world x
# The second query set's query 63 (bench/compare/queries-paper-limited-down.json), no boxes.
START, GOAL, SEED = (0.238, -0.471, 0.746), (0.412, 0.501, 0.474), 1571512986
# A small GA: its curve is not executable here at any size, and the chains after it neither.
SMALL_GA = dict(objective="executable", population=20, generations=4, bounds=1.0, threads=1)


@pytest.fixture(scope="module")
def planned():
    robot = bezga.Robot.preset("paper-limited")
    scene = bezga.Scenario(start=START, goal=GOAL, rpy=SIDEWAYS, safe_distance=0.05)
    corridor = bezga.roadmap(robot, scene)
    result = bezga.Planner(robot, scene, bezga.GAConfig(seed=SEED, **SMALL_GA)).plan(order=3)
    return robot, scene, corridor, result


def test_query_63_is_planned_through_the_crossing_point(planned):
    robot, scene, corridor, result = planned
    assert corridor.solvable and "through the wrist singularity" in corridor.reason, corridor.reason
    crossing = np.array([float(v) for v in re.search(r"straight line at \(([^)]*)\)", corridor.reason)[1].split(",")])

    assert result.status == "executable", result.reason
    assert "the roadmap's polyline itself is" in result.reason
    assert result.segments == len(corridor.path) - 1
    # The chain's segments are the polyline's edges, straight: it passes through the crossing vertex.
    np.testing.assert_array_equal(result.control_points[:, 0, :], corridor.path[:-1])
    assert np.min(np.linalg.norm(corridor.path - crossing, axis=1)) < 1e-3  # the reason prints mm
    assert len(result.path) == scene.points
    np.testing.assert_allclose(result.path[[0, -1]], [START, GOAL], atol=1e-12)

    report = bezga.analyse_path(robot, result.path, rpy=SIDEWAYS, safe_distance=0.05)
    assert report.executable
    assert report.wrist_margin < 1e-2  # it does pass near the singular point


def test_the_polyline_answer_has_a_trajectory(planned):
    robot, _, _, result = planned
    trajectory = result.trajectory(robot, rate=50)
    assert trajectory.status == "executable" and not trajectory.unsafe
    assert trajectory.duration > 0 and np.isfinite(trajectory.q).all()
    # From rest at A to rest at B along the path's own joints.
    np.testing.assert_allclose(robot.fk(trajectory.q[-1])[:3, 3], GOAL, atol=1e-6)
    np.testing.assert_allclose(robot.fk(trajectory.q[0])[:3, 3], START, atol=1e-6)
