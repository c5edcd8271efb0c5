"""The independent resolution-complete check (bench/compare/independent_check.py) and the second
query set (bench/compare/queries-paper-limited-down.json).

The checker runs at h = 5 cm here (its grid takes about a second to build; the bench runs use 3 and
2 cm) on hand-made scenes whose answer is known without either planner: the seed's straight-line
case, the same with a box beside the line (the roadmap's own tests), a box around the goal, a wall
in front of the base between A and B at +-60 deg (joint 1 cannot turn the back way round, +-170 deg
limits), and a joint-limit band from the first query set. The query file's rules are checked like
tests/python/test_bench_queries.py checks the first set's.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import bezga

COMPARE = Path(__file__).resolve().parents[2] / "bench" / "compare"
sys.path.insert(0, str(COMPARE))

import independent_check  # noqa: E402
import make_queries  # noqa: E402
from queries import Query  # noqa: E402

DOWN_FILE = COMPARE / "queries-paper-limited-down.json"
H = 0.05
SEED_A, SEED_B = (-0.1, 0.2, 0.7), (0.3, -0.1, 0.4)
SIDE_BOX = bezga.Box((0.12, 0.0, 0.52), (0.2, 0.1, 0.58))  # across the straight line (test_roadmap.py)
WALL = bezga.Box((0.2, -0.03, -0.5), (1.2, 0.03, 1.5))  # in front of the base, from x = 0.2 m outwards
WALL_A, WALL_B = (0.3, 0.52, 0.4), (0.3, -0.52, 0.4)  # at +60 and -60 deg around the base


@pytest.fixture(scope="module")
def robot():
    return bezga.Robot.preset("paper-limited")


def check(robot, start, goal, boxes=(), rpy=(0.0, 0.0, 0.0)):
    return independent_check.check_query(robot, Query(0, start, goal, tuple(boxes), 1, rpy), 0.05, H)


def test_straight_line_case_is_solvable_and_verified(robot):
    row = check(robot, SEED_A, SEED_B)
    assert row["verdict"] == "solvable" and row["code"] == "solvable-delta"
    assert row["verified"] and row["analyse_executable"]
    assert np.allclose(row["polyline"][0], SEED_A) and np.allclose(row["polyline"][-1], SEED_B)


def test_a_box_beside_the_line_is_passed_clear(robot):
    row = check(robot, SEED_A, SEED_B, [SIDE_BOX])
    assert row["verdict"] == "solvable" and row["verified"]
    assert row["analyse_clearance"] > 0


def test_a_box_around_the_goal_is_an_endpoint_collision(robot):
    half = 0.05
    row = check(robot, SEED_A, SEED_B, [bezga.Box(np.subtract(SEED_B, half), np.add(SEED_B, half))])
    assert (row["verdict"], row["code"]) == ("unsolvable", "endpoint-in-collision")


def test_a_wall_in_front_of_the_base_cuts_every_corridor(robot):
    assert check(robot, WALL_A, WALL_B)["verdict"] == "solvable"  # joint 1 turns 120 deg through the front
    row = check(robot, WALL_A, WALL_B, [WALL])
    assert (row["verdict"], row["code"]) == ("unsolvable", "obstacles-cut")


def test_a_joint_limit_band_leaves_no_corridor(robot):
    # Query 1 of the first set: joint 4 at +148.8 deg at A and -148.8 deg at B on the only shared
    # configuration, limits (-180, 180]: it would have to turn through +-180 deg.
    row = check(robot, (-0.043, 0.552, 0.626), (0.069, 0.02, 0.678))
    assert (row["verdict"], row["code"]) == ("unsolvable", "no-corridor")


def test_angles_are_compared_within_limits_and_modulo_a_full_turn():
    joints = independent_check.JointModel(np.array([-math.pi, -4.0]), np.array([math.pi, 4.0]), np.array([False, True]))
    q = joints.within_limits(np.array([3.0, 3.0]))
    assert q[0] == pytest.approx(3.0)
    d = joints.difference(np.array([3.1, 3.1]), np.array([-3.1, -3.1]))
    assert d[0] == pytest.approx(-6.2)  # a (-pi, pi] joint cannot cross +-pi
    assert d[1] == pytest.approx(2 * math.pi - 6.2)  # a full-turn joint can


# -- the second query set --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def document():
    return json.loads(DOWN_FILE.read_text())


def tool_pose(point, rpy) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = bezga.rotation_from_rpy(rpy)
    T[:3, 3] = point
    return T


def point_box_distance(points, box) -> np.ndarray:
    lo, hi = np.asarray(box["min"]), np.asarray(box["max"])
    return np.linalg.norm(np.maximum(np.maximum(lo - points, points - hi), 0.0), axis=-1)


def test_both_query_files_are_what_make_queries_writes(tmp_path):
    for name, committed in (
        ("paper-limited", COMPARE / "queries-paper-limited.json"),
        ("paper-limited-down", DOWN_FILE),
    ):
        out = tmp_path / f"{name}.json"
        assert make_queries.main(["--set", name, "--out", str(out)]) == 0
        assert out.read_bytes() == committed.read_bytes(), name


def test_down_set_header_and_orientations(document):
    assert document["preset"] == "paper-limited" and document["rpy"] is None
    assert document["seed"] != 20260505  # not the first set's stream
    queries = document["queries"]
    assert [q["index"] for q in queries] == list(range(100))
    seeds = [q["seed"] for q in queries]
    assert len(set(seeds)) == 100 and all(1 <= s < 2**31 for s in seeds)
    down, horizontal, tilted = [math.pi, 0.0, 0.0], [0.0, math.pi / 2, 0.0], [math.pi, -math.pi / 4, 0.0]
    for q in queries:
        assert q["rpy"] == (down if q["index"] % 5 < 3 else horizontal if q["index"] % 5 == 3 else tilted)
    tool_axis = bezga.rotation_from_rpy(down)[:, 2]
    assert np.allclose(tool_axis, [0, 0, -1])  # "down" is the tool's z axis pointing down


def test_down_set_endpoints_reachable_on_a_shared_branch_and_apart(document, robot):
    for q in document["queries"]:
        assert np.linalg.norm(np.subtract(q["goal"], q["start"])) >= document["min_separation"]
        _, valid_start = robot.ik(tool_pose(q["start"], q["rpy"]))
        _, valid_goal = robot.ik(tool_pose(q["goal"], q["rpy"]))
        assert (valid_start & valid_goal).any(), q["index"]


def test_down_set_boxes_clear_of_the_endpoints_and_of_the_arm_there(document, robot):
    counts = []
    for q in document["queries"]:
        counts.append(len(q["boxes"]))
        if not q["boxes"]:
            continue
        ends = np.array([q["start"], q["goal"]])
        for box in q["boxes"]:
            assert np.all(np.subtract(box["max"], box["min"]) > 0)
            assert np.all(point_box_distance(ends, box) >= document["safe_distance"]), q["index"]
        boxes = [bezga.Box(b["min"], b["max"]) for b in q["boxes"]]
        q_start, valid_start = robot.ik(tool_pose(q["start"], q["rpy"]))
        q_goal, valid_goal = robot.ik(tool_pose(q["goal"], q["rpy"]))
        shared = np.flatnonzero(valid_start & valid_goal)
        clearance = np.minimum(robot.arm_clearance(q_start[shared], boxes), robot.arm_clearance(q_goal[shared], boxes))
        assert clearance.max() >= document["safe_distance"], q["index"]
    assert set(counts) == {0, 1, 2}
