"""The committed benchmark queries (bench/compare/queries-paper-limited.json) are what make_queries.py promises.

Checked here with the library alone (no OMPL, nothing imported from bench/), so a hand edit or a
change of the robot model that breaks a query shows up in CI.
"""

import json
from pathlib import Path

import numpy as np
import pytest

import bezga

QUERY_FILE = Path(__file__).resolve().parents[2] / "bench" / "compare" / "queries-paper-limited.json"


@pytest.fixture(scope="module")
def document():
    return json.loads(QUERY_FILE.read_text())


@pytest.fixture(scope="module")
def robot(document):
    return bezga.Robot.preset(document["preset"])


def point_box_distance(points, box) -> np.ndarray:
    lo, hi = np.asarray(box["min"]), np.asarray(box["max"])
    return np.linalg.norm(np.maximum(np.maximum(lo - points, points - hi), 0.0), axis=-1)


def tool_pose(point, rpy) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = bezga.rotation_from_rpy(rpy)
    T[:3, 3] = point
    return T


def test_header(document):
    assert document["preset"] == "paper-limited"
    assert document["rpy"] == [0.0, 0.0, 0.0]
    assert document["safe_distance"] > 0


def test_one_hundred_queries_with_distinct_planner_seeds(document):
    queries = document["queries"]
    assert [q["index"] for q in queries] == list(range(100))
    seeds = [q["seed"] for q in queries]
    assert all(isinstance(s, int) and 1 <= s < 2**31 for s in seeds)
    assert len(set(seeds)) == 100


def test_endpoints_reachable_on_a_shared_branch_and_apart(document, robot):
    queries = document["queries"]
    starts = np.array([q["start"] for q in queries])
    goals = np.array([q["goal"] for q in queries])
    assert np.all(np.linalg.norm(goals - starts, axis=1) >= document["min_separation"])
    valid_start, valid_goal = robot.validity(starts, document["rpy"]), robot.validity(goals, document["rpy"])
    assert valid_start.any(axis=1).all() and valid_goal.any(axis=1).all()
    # An executable path keeps one branch, so some branch must be valid at both ends.
    assert (valid_start & valid_goal).any(axis=1).all()


def test_boxes_valid_and_clear_of_the_endpoints(document):
    counts = []
    for q in document["queries"]:
        counts.append(len(q["boxes"]))
        for box in q["boxes"]:
            bezga.Box(box["min"], box["max"])  # raises on min > max
            assert np.all(np.subtract(box["max"], box["min"]) > 0)
            ends = np.array([q["start"], q["goal"]])
            assert np.all(point_box_distance(ends, box) >= document["safe_distance"]), q["index"]
    assert set(counts) == {0, 1, 2}  # every box count occurs


def test_whole_arm_clear_of_the_boxes_at_both_ends_on_a_shared_branch(document, robot):
    """On some branch valid at A and at B, the link capsules keep the safe distance from every box there."""
    for q in document["queries"]:
        if not q["boxes"]:
            continue
        boxes = [bezga.Box(b["min"], b["max"]) for b in q["boxes"]]
        q_start, valid_start = robot.ik(tool_pose(q["start"], document["rpy"]))
        q_goal, valid_goal = robot.ik(tool_pose(q["goal"], document["rpy"]))
        shared = np.flatnonzero(valid_start & valid_goal)
        assert len(shared), q["index"]
        clearance = np.minimum(robot.arm_clearance(q_start[shared], boxes), robot.arm_clearance(q_goal[shared], boxes))
        assert clearance.max() >= document["safe_distance"], q["index"]
