"""The offset-wrist family (three parallel axes, the Universal Robots arms) from Python."""

import math
from pathlib import Path

import numpy as np

import bezga

ROOT = Path(__file__).resolve().parents[2]
UR5_URDF = ROOT / "examples" / "robots" / "non-spherical" / "ur5.urdf"


def test_ik_method_names_the_family():
    assert bezga.Robot.preset("paper-limited").ik_method == "closed form: spherical wrist"
    for name in ("ur3e", "ur5e", "ur10e", "ur16e"):
        assert bezga.Robot.preset(name).ik_method == "closed form: three parallel axes"
    assert bezga.Robot.from_urdf(UR5_URDF, missing_meshes="fallback").ik_method == "closed form: three parallel axes"


def test_ur5e_preset_is_urs_table():
    ur5e = bezga.Robot.preset("ur5e")
    np.testing.assert_allclose(ur5e.a, [0, -0.425, -0.3922, 0, 0, 0])
    np.testing.assert_allclose(ur5e.d, [0.1625, 0, 0, 0.1333, 0.0997, 0.0996])
    np.testing.assert_allclose(ur5e.lower, [-2 * math.pi] * 6)
    np.testing.assert_allclose(ur5e.max_velocity, [math.pi] * 6)


def test_batch_ik_round_trips_on_a_ur():
    ur10e = bezga.Robot.preset("ur10e")
    q = np.random.default_rng(3).uniform(ur10e.lower, ur10e.upper, size=(500, 6))
    poses = ur10e.fk(q)
    sol = ur10e.ik_details(poses)
    assert sol.q.shape == (500, 8, 6)
    diff = np.abs(np.angle(np.exp(1j * (sol.q - q[:, None, :])))).max(axis=2)
    diff[~sol.valid] = np.inf
    assert (diff.min(axis=1) < 1e-9).all()
    reached = ur10e.fk(np.nan_to_num(sol.q.reshape(-1, 6))).reshape(500, 8, 4, 4)
    err = np.abs(reached - poses[:, None]).max(axis=(2, 3))
    assert (err[sol.reachable] < 1e-9).all()


def test_a_ur5e_plan_is_executable_on_an_easy_query():
    robot = bezga.Robot.preset("ur5e")
    scene = bezga.Scenario(start=(0.45, -0.15, 0.35), goal=(0.35, 0.25, 0.45), rpy=(math.pi, 0.0, 0.0))
    result = bezga.Planner(robot, scene, bezga.GAConfig(seed=0, objective="executable")).plan(order=3)
    assert result.status == "executable", result.reason
    report = bezga.analyse_path(robot, result.path)
    assert report.executable
    # Every sample's tool pose is met by the planned joints.
    poses = robot.fk(result.joint_angles)
    np.testing.assert_allclose(poses[:, :3, 3], result.path, atol=1e-9)


def _ur5e_roadmap_answers():
    robot = bezga.Robot.preset("ur5e")
    down = (math.pi, 0.0, 0.0)
    scenes = [
        bezga.Scenario(start=(0.45, -0.15, 0.35), goal=(0.35, 0.25, 0.45), rpy=down),
        bezga.Scenario(start=(0.30, 0.30, 0.20), goal=(-0.30, 0.35, 0.30), rpy=down),
        bezga.Scenario(start=(0.50, 0.00, 0.60), goal=(0.20, -0.45, 0.15), rpy=(math.pi / 2, 0.0, 0.0)),
    ]
    return [bezga.roadmap(robot, scene, resolution=0.05, cache=False) for scene in scenes]


def test_the_ur5e_roadmap_answers_the_same_on_the_kernel_and_the_scalar_path(monkeypatch):
    # BEZGA_SIMD caps the batch kernels' variant on every call: "scalar" runs the closed form pose by pose.
    kernel_variant = bezga.simd_variant()
    kernel = _ur5e_roadmap_answers()
    monkeypatch.setenv("BEZGA_SIMD", "scalar")
    assert bezga.simd_variant() == "scalar"
    scalar = _ur5e_roadmap_answers()
    assert any(a.solvable for a in kernel), [str(a) for a in kernel]
    for a, b in zip(kernel, scalar):
        assert (a.code, a.branch, a.reason) == (b.code, b.branch, b.reason), (kernel_variant, str(a), str(b))
        np.testing.assert_allclose(a.path, b.path, atol=1e-9)
        np.testing.assert_allclose(a.joints, b.joints, atol=1e-9)


def test_batch_ik_of_a_ur_equals_the_one_pose_solver():
    robot = bezga.Robot.preset("ur5e")
    q = np.random.default_rng(11).uniform(robot.lower, robot.upper, size=(1000, 6))
    poses = robot.fk(q)
    batch = robot.ik_details(poses)
    for i in range(0, 1000, 7):
        one = robot.ik_details(poses[i])
        np.testing.assert_array_equal(batch.valid[i], one.valid)
        np.testing.assert_array_equal(batch.reachable[i], one.reachable)
        np.testing.assert_array_equal(batch.singular[i], one.singular)
        np.testing.assert_allclose(batch.q[i][one.reachable], one.q[one.reachable], atol=1e-9)
