"""Real robots from Python: presets, from_opw, from_urdf, base and tool frames, speed limits, robot files."""

from pathlib import Path

import numpy as np
import pytest

import bezga
from bezga.io.config import parse_config

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "examples" / "robots"
INDUSTRIAL = [
    "kuka-kr6-r700-sixx",
    "abb-irb2400",
    "abb-irb2600",
    "abb-irb4600",
    "fanuc-r2000ib-200r",
    "fanuc-m10ia",
    "staubli-tx40",
]


def random_q(robot, n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(n, 6))


def pose(rpy, xyz):
    t = np.eye(4)
    t[:3, :3] = bezga.robot.rotation_from_rpy(rpy)
    t[:3, 3] = xyz
    return t


def test_every_industrial_preset_is_listed_and_round_trips():
    assert set(INDUSTRIAL) <= set(bezga.Robot.preset_names())
    for name in INDUSTRIAL:
        robot = bezga.Robot.preset(name)
        q = random_q(robot, 200, 1)
        T = robot.fk(q)
        sols, valid = robot.ik(T)
        for i in range(len(q)):
            d = np.abs(np.angle(np.exp(1j * (sols[i] - q[i])))).max(axis=1)
            assert (valid[i] & (d < 1e-9)).any(), (name, i)
        again = bezga.Robot.from_dict(robot.to_dict())
        assert again == robot
        np.testing.assert_allclose(again.fk(q), T, atol=1e-15)


def test_speed_fields_of_the_presets_and_with_joint_speed_limits():
    kr6 = bezga.Robot.preset("kuka-kr6-r700-sixx")
    assert kr6.max_velocity.shape == (6,)
    np.testing.assert_allclose(kr6.max_velocity, np.radians([360, 300, 360, 381, 388, 615]))
    np.testing.assert_allclose(kr6.max_acceleration, 2.5 * kr6.max_velocity)
    slow = kr6.with_joint_speed_limits([1.0] * 6, [2.0] * 6)
    assert slow.max_velocity.tolist() == [1.0] * 6
    with pytest.raises(ValueError, match=r"robot.max_velocity\[2\]"):
        kr6.with_joint_speed_limits([1, 1, -1, 1, 1, 1], [2.0] * 6)
    with pytest.raises(ValueError, match=r"robot.max_acceleration\[0\]"):
        kr6.with_joint_speed_limits([1.0] * 6, [0, 2, 2, 2, 2, 2])


def test_from_opw_equals_the_preset_and_refuses_bad_signs():
    m10 = bezga.Robot.from_opw(
        0.15,
        -0.20,
        0.0,
        0.45,
        0.60,
        0.64,
        0.10,
        offsets=[0, 0, -np.pi / 2, 0, 0, np.pi],
        signs=[1, 1, -1, -1, -1, -1],
        lower=[-3.14, -1.57, -3.14, -3.31, -3.31, -6.28],
        upper=[3.14, 2.79, 4.61, 3.31, 3.31, 6.28],
        name="fanuc-m10ia",
    )
    preset = bezga.Robot.preset("fanuc-m10ia")
    q = random_q(preset, 500, 2)
    np.testing.assert_allclose(m10.fk(q), preset.fk(q), atol=1e-12)
    with pytest.raises(ValueError, match=r"sign_corrections\[3\]"):
        bezga.Robot.from_opw(0.15, -0.2, 0, 0.45, 0.6, 0.64, 0.1, signs=[1, 1, 1, 0.5, 1, 1])


def test_opw_robot_file_equals_the_preset():
    robot = bezga.Robot.from_toml(ROBOTS / "fanuc-m10ia-opw.toml")
    preset = bezga.Robot.preset("fanuc-m10ia")
    q = random_q(preset, 500, 3)
    np.testing.assert_allclose(robot.fk(q), preset.fk(q), atol=1e-12)
    np.testing.assert_allclose(robot.max_velocity, preset.max_velocity)
    np.testing.assert_allclose(robot.max_acceleration, preset.max_acceleration)


@pytest.mark.parametrize(
    "file,preset", [("kuka-kr6-r700-sixx.urdf", "kuka-kr6-r700-sixx"), ("fanuc-m10ia.urdf", "fanuc-m10ia")]
)
def test_from_urdf_equals_the_preset(file, preset):
    u, p = bezga.Robot.from_urdf(ROBOTS / file), bezga.Robot.preset(preset)
    q = random_q(p, 1000, 4)
    np.testing.assert_allclose(u.fk(q), p.fk(q), atol=1e-12)
    np.testing.assert_array_equal(u.lower, p.lower)
    np.testing.assert_array_equal(u.max_velocity, p.max_velocity)
    assert bezga.Robot.from_dict(u.to_dict()) == u


def test_from_urdf_errors():
    with pytest.raises(FileNotFoundError):
        bezga.Robot.from_urdf(ROBOTS / "no-such-arm.urdf")
    with pytest.raises(ValueError, match="no link 'tool9'"):
        bezga.Robot.from_urdf(ROBOTS / "kuka-kr6-r700-sixx.urdf", tip_link="tool9")


def test_a_rounded_angle_in_a_urdf_is_named_as_the_likely_cause(tmp_path):
    # Joint 3's origin tilted by 5e-6 rad (what rpy="1.5708" for pi/2 does): axes 2 and 3 are no
    # longer parallel to the closed form's tolerance; the message says how far and why it happens.
    path = tmp_path / "rounded.urdf"
    text = (ROBOTS / "fanuc-m10ia.urdf").read_text()
    tilted = text.replace('<origin xyz="0 -0.0225 0.6" rpy="0 0 0"/>', '<origin xyz="0 -0.0225 0.6" rpy="5e-06 0 0"/>')
    assert tilted != text
    path.write_text(tilted)
    with pytest.raises(
        ValueError, match=r"axes 2 and 3 .* are 5(\.0*\d*)?e-06 rad from parallel.*tolerance 1e-9\).*rounded value"
    ):
        bezga.Robot.from_urdf(path)
    # A real departure from the family gets no such hint.
    path.write_text(
        text.replace('<origin xyz="0 -0.0225 0.6" rpy="0 0 0"/>', '<origin xyz="0 -0.0225 0.6" rpy="0.2 0 0"/>')
    )
    with pytest.raises(ValueError, match=r"from parallel") as caught:
        bezga.Robot.from_urdf(path)
    assert "rounded value" not in str(caught.value)


def test_malformed_urdf_names_file_and_line(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text((ROBOTS / "kuka-kr6-r700-sixx.urdf").read_text().replace("</joint>", "</joint", 1))
    with pytest.raises(ValueError, match=r"broken\.urdf:\d+: not valid XML"):
        bezga.Robot.from_urdf(path)


def test_ik_of_a_world_pose_is_the_flange_ik_of_the_mapped_pose():
    B, T = pose((0.2, -0.1, 0.9), (1.0, 0.5, 0.3)), pose((0.0, 0.4, 0.0), (0.0, 0.03, 0.12))
    flange = bezga.Robot.preset("kuka-kr6-r700-sixx")
    world = flange.with_base(B).with_tool(T)
    np.testing.assert_array_equal(world.base, B)
    q = random_q(world, 300, 5)
    poses = world.fk(q)
    np.testing.assert_allclose(poses, B @ flange.fk(q) @ T, atol=1e-12)
    qw, vw = world.ik(poses)
    qf, vf = flange.ik(np.linalg.inv(B) @ poses @ np.linalg.inv(T))
    np.testing.assert_array_equal(vw, vf)
    reach = ~np.isnan(qw)
    np.testing.assert_allclose(qw[reach], qf[reach], atol=1e-9)
    with pytest.raises(ValueError, match="robot.tool"):
        flange.with_tool(np.diag([2.0, 1, 1, 1]))


def test_planner_and_validity_work_in_the_world_frame():
    # The same arm mounted 1 m along x plans the same scene moved 1 m along x: same validity.
    robot = bezga.Robot.preset("kuka-kr6-r700-sixx").with_tool(pose((0, 0, 0), (0, 0, 0.05)))
    moved = robot.with_base(pose((0, 0, 0), (1.0, 0.0, 0.0)))
    points = np.random.default_rng(6).uniform([-0.5, -0.5, 0.1], [0.5, 0.5, 0.9], size=(300, 3))
    np.testing.assert_array_equal(robot.validity(points), moved.validity(points + [1.0, 0, 0]))
    assert robot.validity(points).any()


def test_robot_file_frames_and_keys(tmp_path):
    table = {
        **bezga.Robot.preset("paper-limited").to_dict(),
        "unit": "rad",
        "base": {"xyz": [0.1, 0.2, 0.3], "rpy": [0.0, 0.0, 0.5]},
        "tool": {"xyz": [0, 0, 0.1]},
    }
    robot = bezga.Robot.from_dict(table)
    np.testing.assert_allclose(robot.base[:3, 3], [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match=r"robot.tool.xyz"):
        bezga.Robot.from_dict({**table, "tool": {"xyz": [0, 0]}})
    with pytest.raises(ValueError, match=r"robot.signs"):
        bezga.Robot.from_dict({**table, "signs": [1, 1, 2, 1, 1, 1]})
    with pytest.raises(ValueError, match="give one of dh, opw or urdf"):
        bezga.Robot.from_dict({**table, "urdf": "x.urdf"})


def test_run_file_with_a_urdf_robot():
    # The seed's default line is outside this arm's limits: reach is not what this test is about.
    config = parse_config(
        {"robot": {"urdf": "robots/kuka-kr6-r700-sixx.urdf"}, "orders": [2]},
        base_dir=ROOT / "examples",
        check_reach=False,
    )
    assert config.robot.name == "kuka-kr6-r700-sixx"
    problems = None
    try:
        parse_config({"robot": {"urdf": "robots/missing.urdf"}}, base_dir=ROOT / "examples")
    except bezga.io.config.ConfigError as exc:
        problems = exc.problems
    assert problems and "robot.urdf" in problems[0]


def test_example_run_file_plans_on_the_urdf_robot():
    config = bezga.io.config.load_config(ROOT / "examples" / "kr6-urdf-seed-obstacle.toml")
    assert config.robot.name == "kuka-kr6-r700-sixx"
    np.testing.assert_allclose(config.robot.tool[:3, 3], [0, 0, 0.05])
    ga = bezga.GAConfig(population=20, generations=5, seed=0)
    result = bezga.Planner(config.robot, config.scenario, ga).plan(order=3)
    assert result.path.shape[1] == 3
    assert result.best_fitness > 0


def test_opw_yaml_robot_file_equals_the_preset_to_the_files_rounding(tmp_path):
    robot = bezga.Robot.from_toml(ROBOTS / "fanuc-m10ia-yaml.toml")
    preset = bezga.Robot.preset("fanuc-m10ia")
    q = random_q(preset, 500, 7)
    np.testing.assert_allclose(robot.fk(q), preset.fk(q), atol=1e-10)  # offsets to 11 decimals in the YAML
    bad = tmp_path / "bad.yaml"
    bad.write_text("kinematics_solver_geometric_parameters:\n  a1: zero\n")
    (tmp_path / "arm.toml").write_text(
        'opw = "bad.yaml"\n[limits]\nlower = [-1,-1,-1,-1,-1,-1]\nupper = [1,1,1,1,1,1]\n'
    )
    with pytest.raises(ValueError, match=r"bad\.yaml:2: a1: not a number"):
        bezga.Robot.from_toml(tmp_path / "arm.toml")
