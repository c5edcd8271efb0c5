"""The task's orientation freedom (free rotation about the tool axis, tilt tolerance): the scenario,
the run file and the batch table carry it, bad values are refused naming the field."""

from __future__ import annotations

import math

import numpy as np
import pytest

import bezga
from bezga.io.config import parse_config
from bezga.io.log import read_log_bundle, summarise_log, write_log
from bezga.report.text import orientation_freedom
from bezga.robot import rotation_from_rpy


def test_scenario_carries_the_freedom_to_the_core():
    s = bezga.Scenario(free_axis_rotation=(-math.pi, math.pi / 2), tilt_tolerance=0.1)
    assert s.free_axis_rotation == (-math.pi, math.pi / 2)
    assert s.has_orientation_freedom
    core = bezga.scenario.to_core_scenario(s)
    assert tuple(core.free_axis_rotation) == (-math.pi, math.pi / 2)
    assert core.tilt_tolerance == 0.1
    assert core.has_orientation_freedom()
    assert not bezga.Scenario().has_orientation_freedom
    assert not bezga.scenario.to_core_scenario(bezga.Scenario()).has_orientation_freedom()


@pytest.mark.parametrize(
    ("given", "message"),
    [
        ({"free_axis_rotation": (1.0, 0.0)}, r"free_axis_rotation \(lo, hi\) must have lo <= hi"),
        ({"free_axis_rotation": (0.0, 7.0)}, "free_axis_rotation must span at most 2 pi"),
        ({"free_axis_rotation": (0.0, math.nan)}, "free_axis_rotation must be finite"),
        ({"free_axis_rotation": (0.0, 1.0, 2.0)}, "free_axis_rotation"),
        ({"tilt_tolerance": -0.1}, "tilt_tolerance must be at least 0"),
        ({"tilt_tolerance": 2.0}, "tilt_tolerance must be at least 0 and below pi/2"),
    ],
)
def test_bad_freedom_is_a_value_error_naming_the_field(given, message):
    with pytest.raises(ValueError, match=message):
        bezga.Scenario(**given)


def test_the_run_file_reads_and_checks_the_freedom(tmp_path):
    config = parse_config(
        {"scenario": {"free_axis_rotation": [-1.5, 1.5], "tilt_tolerance": 0.05}}, base_dir=tmp_path, check_reach=False
    )
    assert config.scenario.free_axis_rotation == (-1.5, 1.5)
    assert config.scenario.tilt_tolerance == 0.05
    with pytest.raises(ValueError, match="scenario.tilt_tolerance"):
        parse_config({"scenario": {"tilt_tolerance": -1}}, base_dir=tmp_path, check_reach=False)


def test_the_summary_says_the_freedom():
    s = bezga.Scenario(free_axis_rotation=(-math.pi, math.pi), tilt_tolerance=math.radians(5))
    assert orientation_freedom(s) == (
        ", the rotation about the tool axis free in [-180, 180] deg, the tool axis within 5 deg of nominal"
    )
    assert orientation_freedom(bezga.Scenario()) == ""


# A pick from above: the tool's z axis down (roll pi), the rotation about it free over a full turn.
DOWN = (math.pi, 0.0, 0.0)
PICK = dict(start=(0.3, 0.2, 0.1), goal=(0.3, -0.2, 0.1), rpy=DOWN, points=200)
FAST = dict(population=24, generations=15, seed=3, objective="executable")


def _plan(robot, scenario, threads=1, order=3):
    return bezga.Planner(robot, scenario, bezga.GAConfig(threads=threads, **FAST)).plan(order)


@pytest.fixture(scope="module")
def pick():
    robot = bezga.Robot.preset("paper-limited")
    scenario = bezga.Scenario(**PICK, free_axis_rotation=(-math.pi, math.pi))
    return robot, scenario, _plan(robot, scenario)


def test_a_pick_from_above_keeps_the_tool_axis_down_and_the_angle_continuous(pick):
    robot, scenario, result = pick
    n = scenario.points
    assert result.orientations.shape == (n, 3, 3)
    axis = result.orientations[:, :, 2]
    off = np.arccos(np.clip(-axis[:, 2], -1, 1))
    assert np.max(off) <= 1e-9, f"tool axis off down by {np.max(off)} rad"
    angle = result.freedom[:, 0]
    assert result.freedom.shape == (n, 3)
    assert np.all((angle >= -math.pi) & (angle <= math.pi))
    assert np.max(np.abs(np.diff(angle))) < 0.05  # a Bézier over 200 points: small steps
    nominal = rotation_from_rpy(DOWN)
    for i in (0, n // 2, n - 1):  # R = nominal Rz(angle)
        c, s = math.cos(angle[i]), math.sin(angle[i])
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        assert np.allclose(result.orientations[i], nominal @ turn, atol=1e-12)


def test_the_status_is_the_analysis_along_the_planned_rotations(pick):
    robot, scenario, result = pick
    report = bezga.analyse_path(robot, result.path, orientations=result.orientations, obstacles=scenario.obstacles)
    assert report.executable == (result.coverage == 1.0)
    assert report.coverage == pytest.approx(result.coverage)
    assert result.analyse(robot).coverage == report.coverage
    if result.status == "executable":
        traj = result.trajectory(robot)
        assert np.allclose(traj.q[0], report.joint_angles[report.stretch[0]])


def test_freedom_runs_are_the_same_on_one_and_two_threads(pick):
    robot, scenario, one = pick
    two = _plan(robot, scenario, threads=2)
    assert two.best_fitness == one.best_fitness
    assert np.array_equal(two.path, one.path)
    assert np.array_equal(two.freedom, one.freedom)
    assert np.array_equal(two.orientations, one.orientations)
    assert (two.status, two.reason) == (one.status, one.reason)


def test_a_tilt_stays_within_its_tolerance():
    robot = bezga.Robot.preset("paper-limited")
    tolerance = math.radians(5)
    scenario = bezga.Scenario(**PICK, free_axis_rotation=(-math.pi, math.pi), tilt_tolerance=tolerance)
    # The paper objective runs the plain GA from random genes: every tilt gene is searched.
    result = bezga.Planner(robot, scenario, bezga.GAConfig(population=24, generations=5, seed=3)).plan(3)
    tilt = np.hypot(result.freedom[:, 1], result.freedom[:, 2])
    assert np.max(tilt) <= tolerance + 1e-12
    off = np.arccos(np.clip(-result.orientations[:, 2, 2], -1, 1))  # the axis's angle from down
    assert np.max(off) <= tolerance + 1e-9
    assert np.max(off) > 0  # the tilt genes do move the axis


def test_a_fixed_orientation_gives_its_rotation_at_every_point_and_no_profile():
    robot = bezga.Robot.preset("paper-limited")
    result = bezga.Planner(robot, bezga.Scenario(points=50), bezga.GAConfig(population=8, generations=2)).plan(3)
    assert np.array_equal(result.orientations, np.broadcast_to(np.eye(3), (50, 3, 3)))
    assert result.freedom.shape == (0, 3)


def test_the_log_keeps_the_orientations(pick, tmp_path):
    robot, scenario, result = pick
    ga = bezga.GAConfig(**FAST)
    path = write_log(tmp_path / "pick.mcap", result, robot=robot, scenario=scenario, ga=ga)
    back = read_log_bundle(path)
    assert back.result == result
    assert back.scenario.free_axis_rotation == scenario.free_axis_rotation
    assert "the rotation about the tool axis free in [-180, 180] deg" in summarise_log(path)


def test_analyse_path_refuses_orientations_of_the_wrong_shape():
    robot = bezga.Robot.preset("paper-limited")
    points = np.linspace((0.3, 0.2, 0.1), (0.3, -0.2, 0.1), 10)
    with pytest.raises(ValueError, match=r"orientations must have shape \(10, 3, 3\)"):
        bezga.analyse_path(robot, points, orientations=np.zeros((9, 3, 3)))
    with pytest.raises(ValueError, match="orientations must be finite rotation matrices"):
        bezga.analyse_path(robot, points, orientations=np.zeros((10, 3, 3)))


@pytest.mark.parametrize("objective", ["paper", "executable"])
def test_a_ga_search_over_the_freedom_is_the_same_on_one_and_two_threads(objective):
    robot = bezga.Robot.preset("paper-limited")
    scenario = bezga.Scenario(**PICK, free_axis_rotation=(-2.0, 1.0), tilt_tolerance=0.05)
    runs = [
        bezga.Planner(
            robot,
            scenario,
            bezga.GAConfig(
                population=16, generations=6, seed=5, threads=t, objective=objective, refine=objective == "executable"
            ),
        ).plan(4)
        for t in (1, 2)
    ]
    one, two = runs
    assert one.evaluations > 1
    assert two.best_fitness == one.best_fitness
    assert np.array_equal(two.freedom_control_points, one.freedom_control_points)
    assert np.array_equal(two.orientations, one.orientations)
    assert np.all((one.freedom[:, 0] >= -2.0) & (one.freedom[:, 0] <= 1.0))


def test_a_query_infeasible_at_its_fixed_rotation_is_planned_with_the_rotation_free():
    # A tool turned 90 deg about x: its axis is perpendicular to joint 6, so turning about it moves
    # theta4..theta6 and the free angle is a real dimension.
    mount = np.eye(4)
    mount[:3, :3] = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
    robot = bezga.Robot.preset("paper-limited").with_tool(mount)
    query = dict(start=(0.3, -0.1, 0.4), goal=(0.4, 0.1, 0.2), points=300)
    ga = bezga.GAConfig(population=24, generations=20, seed=1, objective="executable", threads=1)
    fixed = bezga.Planner(robot, bezga.Scenario(**query), ga).plan(3)
    assert fixed.status == "infeasible"
    scenario = bezga.Scenario(**query, free_axis_rotation=(-math.pi, math.pi))
    free = bezga.Planner(robot, scenario, ga).plan(3)
    assert free.status == "executable", free.reason
    report = bezga.analyse_path(robot, free.path, orientations=free.orientations)
    assert report.executable and report.within_precision
    nominal_axis = np.eye(3)[:, 2]  # rpy = 0: the tool axis stays world z
    assert np.max(np.abs(free.orientations[:, :, 2] - nominal_axis)) <= 1e-12
    traj = free.trajectory(robot)
    assert traj.status == "executable"


def test_the_batch_columns_reach_the_planner(tmp_path):
    import pyarrow.parquet as pq

    from bezga import batch

    settings = tmp_path / "settings.toml"
    settings.write_text(
        'orders = [3]\n[robot]\npreset = "paper-limited"\n[scenario]\npoints = 120\n'
        '[ga]\npopulation = 12\ngenerations = 4\nobjective = "executable"\n',
        encoding="utf-8",
    )
    path = tmp_path / "q.csv"
    start, goal = PICK["start"], PICK["goal"]
    path.write_text(
        f'id,start,goal,rpy,free_axis_rotation,tilt_tolerance\npick,"{list(start)}","{list(goal)}",'
        f'"{list(DOWN)}","[-1.0, 1.0]",0.02\n',
        encoding="utf-8",
    )
    batch.run_batch(path, settings, tmp_path / "out", engine="inprocess")
    row = pq.read_table(tmp_path / "out" / batch.RESULTS).to_pylist()[0]
    scenario = bezga.Scenario(
        start=start, goal=goal, rpy=DOWN, points=120, free_axis_rotation=(-1.0, 1.0), tilt_tolerance=0.02
    )
    direct = bezga.Planner(
        bezga.Robot.preset("paper-limited"),
        scenario,
        bezga.GAConfig(population=12, generations=4, objective="executable"),
    ).plan(3)
    assert (row["status"], row["reason"]) == (direct.status, direct.reason)
    assert row["fitness"] == direct.best_fitness
    assert row["one_branch"] == (direct.coverage == 1.0)


def test_a_query_executable_at_the_nominal_rotation_is_not_lost_with_the_rotation_free():
    """Query 18 of bench/compare/queries-paper-limited.json: at its fixed rotation only a C2 chain
    through the roadmap's polyline is executable, which the search over the freedom has not; with the
    rotation free the planner falls back on the nominal rotation, and the answer holds the angle at 0."""
    robot = bezga.Robot.preset("paper-limited")
    box = bezga.Box((-0.506, -0.115, 0.497), (-0.334, -0.054, 0.658))
    ends = dict(start=(-0.579, 0.155, 0.678), goal=(0.051, -0.656, 0.321), obstacles=[box], safe_distance=0.05)
    ga = bezga.GAConfig(objective="executable", population=40, generations=20, seed=446429690, threads=1)
    fixed = bezga.Planner(robot, bezga.Scenario(**ends), ga).plan(3)
    assert fixed.status == "executable" and "C2 chain" in fixed.reason, fixed.reason
    free = bezga.Planner(robot, bezga.Scenario(**ends, free_axis_rotation=(-math.pi, math.pi)), ga).plan(3)
    assert free.status == "executable", free.reason
    assert "held at the nominal" in free.reason and "C2 chain" in free.reason, free.reason
    assert free.freedom.shape == (len(free.path), 3) and not free.freedom.any()
    np.testing.assert_array_equal(free.path, fixed.path)
    report = free.analyse(robot)
    assert report.executable and report.arm_clearance >= 0.05
