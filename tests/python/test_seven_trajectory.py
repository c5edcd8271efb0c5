"""Seven-joint trajectories: TOPP-RA over the seven joints of a planned Panda path (RedundantPlanResult.trajectory,
bezga.time_parameterize with a RedundantRobot). Every streamed sample within every joint's velocity and
acceleration limit by finite differences of the positions (not the code's own qd, qdd), the motion through the
path, a plan that is not executable refused with its status and reason, and the duration against toppra's."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import bezga

ROOT = Path(__file__).resolve().parents[2]
PANDA = ROOT / "examples" / "robots" / "non-spherical" / "panda.urdf"
DOWN = (np.pi, 0.0, 0.0)
GA = dict(population=30, generations=30, seed=3, objective="executable")


@pytest.fixture(scope="module")
def panda_plan():
    robot = bezga.RedundantRobot.from_urdf(PANDA)
    scenario = bezga.Scenario(start=(0.45, -0.25, 0.35), goal=(0.45, 0.25, 0.45), rpy=DOWN, points=200)
    result = robot.plan(scenario, bezga.GAConfig(threads=1, **GA), order=3)
    assert result.status == "executable", result.reason
    return robot, result


def test_the_panda_limits_are_its_urdf_velocities():
    robot = bezga.RedundantRobot.from_urdf(PANDA)
    # franka_description's panda.urdf: 2.175 rad/s for joints 1-4, 2.61 rad/s for 5-7.
    np.testing.assert_array_equal(robot.max_velocity, [2.175] * 4 + [2.61] * 3)
    np.testing.assert_allclose(robot.max_acceleration, 2.5 * robot.max_velocity, rtol=1e-15)


def test_a_seven_joint_trajectory_keeps_every_limit_and_follows_the_path(panda_plan):
    robot, result = panda_plan
    rate = 250.0
    traj = result.trajectory(robot, max_tool_speed=0.5, rate=rate)
    assert traj.q.shape == (len(traj.t), 7) and traj.joints == 7
    assert (traj.status, traj.reason) == (result.status, result.reason) and not traj.unsafe
    np.testing.assert_array_equal(traj.q[0], result.joints[0])
    np.testing.assert_allclose(traj.q[-1], result.joints[-1], atol=1e-12, rtol=0)
    # Finite differences of the streamed positions, the controller's view: within every joint's limit.
    velocity = (traj.q[2:] - traj.q[:-2]) * rate / 2
    acceleration = (traj.q[2:] - 2 * traj.q[1:-1] + traj.q[:-2]) * rate**2
    assert np.all(np.abs(velocity) <= robot.max_velocity * 1.01)
    assert np.all(np.abs(acceleration) <= robot.max_acceleration * 1.01 + 1e-6)
    # The tool speed by finite differences of the seven-joint FK.
    tool = robot.fk(traj.q)[:, :3, 3]
    assert np.linalg.norm(tool[2:] - tool[:-2], axis=1).max() * rate / 2 <= 0.5 * 1.01
    # Through the path: every sample's tool point is on the planned path (to the spline's error between
    # the path's samples), every path point near a streamed sample, and the joints stay within limits.
    gaps = np.linalg.norm(tool[:, None, :] - result.path[None, :, :], axis=2)
    spacing = np.linalg.norm(np.diff(result.path, axis=0), axis=1).max()
    assert gaps.min(axis=1).max() <= spacing
    assert gaps.min(axis=0).max() <= 0.5 / rate + 1e-9
    assert np.all(traj.q >= np.array(robot.lower) - 1e-9) and np.all(traj.q <= np.array(robot.upper) + 1e-9)


def test_a_seven_joint_trajectory_is_bezga_time_parameterize_of_the_joints(panda_plan):
    robot, result = panda_plan
    direct = bezga.time_parameterize(robot, result.joints, rate=500)
    via = result.trajectory(robot, rate=500)
    assert via == direct.marked(result.status, result.reason)
    with pytest.raises(ValueError, match=r"max_velocity must have 7 entries|max_velocity.*7"):
        bezga.time_parameterize(robot, result.joints, max_velocity=[1.0] * 6)
    with pytest.raises(ValueError, match=r"q_path must have shape .*7\), got \(200, 6\)"):
        bezga.time_parameterize(robot, result.joints[:, :6])


def test_a_plan_that_is_not_executable_refuses_its_trajectory(panda_plan):
    from bezga.redundant_plan import _seven_joint_result

    robot, result = panda_plan
    steep = np.array(result.plan.freedom, copy=True)
    steep[100:, 0] += 0.5  # joint 7 jumps half a radian between points 99 and 100
    jumped = _seven_joint_result(
        robot, result.sub_arm, robot.sub_arm_turn, dataclasses.replace(result.plan, freedom=steep)
    )
    assert jumped.status == "not-found"
    with pytest.raises(
        ValueError, match=r"status is 'not-found': joint 7 moves 0\.49\d* rad between points 99 and 100"
    ):
        jumped.trajectory(robot)
    study = jumped.trajectory(robot, unsafe_ok=True)
    assert study.unsafe and study.status == "not-found" and study.reason == jumped.reason
    with pytest.raises(TypeError, match="RedundantRobot"):
        result.trajectory(result.sub_arm)


def test_the_seven_joint_duration_agrees_with_toppra(panda_plan):
    pytest.importorskip("toppra", reason="toppra (the bench extra) is not installed")
    import toppra
    import toppra.algorithm
    import toppra.constraint

    robot, result = panda_plan
    q = result.joints
    s = np.linspace(0.0, 1.0, len(q))
    toppra.setup_logging("WARNING")
    path = toppra.SplineInterpolator(s, q)
    velocity, acceleration = robot.max_velocity, robot.max_acceleration
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.column_stack([-velocity, velocity])),
        toppra.constraint.JointAccelerationConstraint(
            np.column_stack([-acceleration, acceleration]),
            discretization_scheme=toppra.constraint.DiscretizationType.Collocation,
        ),
    ]
    instance = toppra.algorithm.TOPPRA(constraints, path, gridpoints=s, solver_wrapper="seidel")
    theirs = instance.compute_trajectory(0, 0).duration
    ours = bezga.time_parameterize(robot, q).optimal_duration
    assert ours == pytest.approx(theirs, rel=0.02)
