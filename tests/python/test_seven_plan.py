"""Planning seven-joint arms (RedundantRobot.plan): joint 7 is the path's redundancy parameter, planned as
the turn about the tool axis of the six-joint sub-arm. The plan's joint 7 stays continuous (each step
within the step limit) and within its limits, the seven-joint FK at the result's joints is the path's
pose, the answer does not depend on the thread count, and a query the joint cannot help keeps the
six-joint wording. The 10^5-configuration round trips of the sub-arms run in C++
(tests/cpp/test_sub_arm.cpp)."""

import dataclasses
import pickle
from pathlib import Path

import numpy as np
import pytest

import bezga

ROOT = Path(__file__).resolve().parents[2]
PANDA = ROOT / "examples" / "robots" / "non-spherical" / "panda.urdf"
DOWN = (np.pi, 0.0, 0.0)  # the tool's z axis pointing down


def seven_arm(name):
    return bezga.RedundantRobot.from_urdf(PANDA) if name == "panda" else bezga.RedundantRobot.preset(name)


# A point-to-point query in front of each arm, tool down, and a GA small enough for a unit test.
QUERIES = {
    "panda": ((0.45, -0.25, 0.35), (0.45, 0.25, 0.45)),
    "iiwa14": ((0.55, -0.3, 0.45), (0.5, 0.3, 0.6)),
}
GA = dict(population=30, generations=30, seed=3, objective="executable")


def plan(name, threads=1):
    robot = seven_arm(name)
    start, goal = QUERIES[name]
    scenario = bezga.Scenario(start=start, goal=goal, rpy=DOWN, points=200)
    return robot, scenario, robot.plan(scenario, bezga.GAConfig(threads=threads, **GA), order=3)


@pytest.mark.parametrize("name", ["panda", "iiwa14"])
def test_the_sub_arm_turned_by_joint_7_is_the_seven_joint_arm(name):
    robot = seven_arm(name)
    sub = robot.sub_arm()
    assert isinstance(sub, bezga.Robot)
    assert sub.ik_method == "closed form: joint 7 held (sub-arm of a seven-joint arm)"
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.lower, robot.upper, size=(200, 7))
    turn = robot.sub_arm_turn
    c, s = np.cos(turn * q[:, 6]), np.sin(turn * q[:, 6])
    rz = np.zeros((200, 4, 4))
    rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2], rz[:, 3, 3] = c, -s, s, c, 1, 1
    np.testing.assert_allclose(sub.fk(q[:, :6]) @ rz, robot.fk(q), atol=1e-12, rtol=0)
    # Its batch IK (no kernel: the scalar solver) has q among its valid branches (angles mod 2π).
    angles, valid = sub.ik(sub.fk(q[:, :6]))
    turns = np.remainder(angles - q[:, None, :6] + np.pi, 2 * np.pi) - np.pi
    assert ((np.abs(turns).max(axis=2) < 1e-9) & valid).any(axis=1).all()


@pytest.mark.parametrize("name", ["panda", "iiwa14"])
def test_a_seven_joint_plan_keeps_joint_7_continuous_and_within_its_limits(name):
    robot, scenario, result = plan(name)
    assert result.status == "executable", result.reason
    assert result.status == result.plan.status and result.reason == result.plan.reason
    n = scenario.points
    assert result.joints.shape == (n, 7) and result.redundancy.shape == (n,)
    assert np.isfinite(result.joints).all()
    q7 = result.redundancy
    np.testing.assert_array_equal(result.joints[:, 6], q7)
    assert np.all(q7 >= robot.lower[6]) and np.all(q7 <= robot.upper[6])
    assert np.abs(np.diff(q7)).max() <= bezga.executable.default_max_joint_step(n)
    assert np.abs(np.diff(result.joints[:, :6], axis=0)).max() <= bezga.executable.default_max_joint_step(n)
    assert np.ptp(q7) > 0 or result.plan.freedom.shape == (n, 3)  # the profile is the plan's angle curve
    # Every sample's seven-joint FK at the result's joints is the path's pose: the path point and the
    # task's orientation (the scenario's rotation; joint 7 undoes the sub-arm's turn).
    poses = robot.fk(result.joints)
    np.testing.assert_allclose(poses[:, :3, 3], result.path, atol=1e-9, rtol=0)
    nominal = bezga.rotation_from_rpy(DOWN)
    np.testing.assert_allclose(poses[:, :3, :3], np.repeat(nominal[None], n, axis=0), atol=1e-9, rtol=0)
    np.testing.assert_allclose(result.orientations, poses[:, :3, :3], atol=1e-9, rtol=0)
    assert result.analysis.executable
    assert result.summary().startswith("executable")
    # The sub-arm's six-joint trajectory would leave joint 7 out: refused, not handed out.
    with pytest.raises(ValueError, match="would leave joint 7 out"):
        result.plan.trajectory(result.sub_arm)


def test_a_seven_joint_plan_is_the_same_whatever_the_thread_count():
    _, _, one = plan("panda", threads=1)
    _, _, two = plan("panda", threads=2)
    np.testing.assert_array_equal(one.joints, two.joints)
    np.testing.assert_array_equal(one.path, two.path)
    assert (one.status, one.reason) == (two.status, two.reason)


def test_a_query_joint_7_cannot_help_keeps_the_six_joint_wording():
    robot = seven_arm("panda")
    far = bezga.Scenario(start=(2.0, 0.0, 0.4), goal=(0.45, 0.25, 0.45), rpy=DOWN, points=100)
    with pytest.raises(ValueError, match=r"scenario\.start .* is out of reach"):
        robot.plan(far, bezga.GAConfig(**GA))


def test_a_seven_joint_plan_refuses_its_own_free_rotation_and_an_off_axis_tool():
    robot = seven_arm("panda")
    with pytest.raises(ValueError, match="scenario.free_axis_rotation must be None for a seven-joint plan"):
        robot.plan(bezga.Scenario(free_axis_rotation=(0.0, 1.0)), bezga.GAConfig(**GA))
    tool = np.eye(4)
    tool[0, 3] = 0.05
    with pytest.raises(ValueError, match="0.05 m off the axis"):
        robot.with_tool(tool).sub_arm()
    with pytest.raises(TypeError, match="pickle the bezga.RedundantRobot and call its sub_arm"):
        pickle.dumps(robot.sub_arm())
    assert pickle.loads(pickle.dumps(robot)).sub_arm() == robot.sub_arm()


def test_joint7_interval_is_the_turn_joint_7_allows():
    from bezga.redundant_plan import joint7_turn_interval

    assert joint7_turn_interval(-2.9, 2.8, 1.0) == (-2.8, 2.9)
    assert joint7_turn_interval(-2.9, 2.8, -1.0) == (-2.9, 2.8)
    lo, hi = joint7_turn_interval(-4.0, 4.0, 1.0)
    assert hi - lo == pytest.approx(2 * np.pi)


def test_an_executable_sub_arm_plan_whose_joint_7_jumps_is_not_found():
    from bezga.redundant_plan import _seven_joint_result

    robot, scenario, result = plan("panda")
    assert result.status == "executable", result.reason
    steep = np.array(result.plan.freedom, copy=True)
    steep[100:, 0] += 0.5  # joint 7 would jump half a radian between points 99 and 100
    jumped = dataclasses.replace(result.plan, freedom=steep)
    seven = _seven_joint_result(robot, result.sub_arm, robot.sub_arm_turn, jumped)
    assert seven.status == "not-found"
    assert seven.reason.startswith("joint 7 moves 0.49") and "between points 99 and 100" in seven.reason
    assert seven.largest_redundancy_step == pytest.approx(0.5, abs=0.05)


@pytest.mark.parametrize("name", ["panda", "iiwa14"])
def test_the_core_seven_joint_result_is_the_numpy_derivation_bit_for_bit(name):
    # RedundantRobot.plan's seven joints, profile, status and analysis come from the core
    # (planning/redundant_plan.hpp); _seven_joint_result works them out again in NumPy from the same
    # sub-arm plan, as RedundantRobot.plan did before the core did.
    from bezga.redundant_plan import _seven_joint_result

    robot, scenario, result = plan(name)
    # The sub-arm's plan is the six-joint planner's on the scenario with joint 7's turn free.
    sub_plan = bezga.Planner(result.sub_arm, result.plan.scenario, bezga.GAConfig(threads=1, **GA)).plan(3)
    np.testing.assert_array_equal(sub_plan.path, result.plan.path)
    np.testing.assert_array_equal(sub_plan.freedom, result.plan.freedom)
    assert result.plan.scenario == dataclasses.replace(
        scenario, free_axis_rotation=result.plan.scenario.free_axis_rotation
    )
    again = _seven_joint_result(robot, result.sub_arm, robot.sub_arm_turn, sub_plan)
    np.testing.assert_array_equal(result.joints, again.joints)
    np.testing.assert_array_equal(result.redundancy, again.redundancy)
    np.testing.assert_array_equal(result.analysis.joint_angles, again.analysis.joint_angles)
    np.testing.assert_allclose(result.orientations, again.orientations, atol=1e-15, rtol=0)
    assert (result.status, result.reason, result.warnings) == (again.status, again.reason, again.warnings)
    assert result.max_joint_step == again.max_joint_step
    assert result.largest_redundancy_step == again.largest_redundancy_step
    assert result.analysis.executable == again.analysis.executable
    assert result.analysis.arm_clearance == again.analysis.arm_clearance
