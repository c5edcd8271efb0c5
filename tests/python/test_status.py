"""One status for every result (cpp/include/bezga/planning/status.hpp): the issue's cases on their real outcomes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import bezga

PAPER = bezga.Robot.preset("paper")
TABLE5_BOX = bezga.Box((-0.1, 0.0, 0.3), (0.4, 0.4, 0.5))  # Table 5, order 4


@pytest.fixture(scope="module")
def infeasible_order4():
    scene = bezga.Scenario(obstacles=(TABLE5_BOX,))
    return bezga.Planner(PAPER, scene, bezga.GAConfig(objective="executable")).plan(4)


def test_the_infeasible_order4_case_says_so_everywhere_in_the_result(infeasible_order4):
    r = infeasible_order4
    assert r.status == "infeasible" and r.reason
    assert r.summary().startswith(f"order 4: infeasible ({r.reason})")
    assert "executable" not in r.summary().replace("infeasible", "")
    assert r.scenario.obstacles == (TABLE5_BOX,)
    assert isinstance(r.warnings, tuple) and len(set(r.warnings)) == len(r.warnings)


def test_trajectory_refuses_the_infeasible_case_naming_status_and_reason(infeasible_order4):
    with pytest.raises(ValueError, match="status is 'infeasible'") as caught:
        infeasible_order4.trajectory(PAPER)
    assert infeasible_order4.reason in str(caught.value)


def test_unsafe_ok_returns_the_trajectory_and_says_so(infeasible_order4):
    traj = infeasible_order4.trajectory(PAPER, unsafe_ok=True)
    assert traj.unsafe and traj.status == "infeasible" and traj.reason == infeasible_order4.reason
    assert traj.summary().startswith("UNSAFE")
    assert traj.duration > 0


@pytest.mark.parametrize("objective", ["paper", "executable"])
def test_a_path_whose_arm_penetrates_a_box_is_never_executable(objective):
    # The straight line passes through the box: links and tool inside it.
    box = bezga.Box((0.0, -0.05, 0.45), (0.2, 0.15, 0.65))
    scene = bezga.Scenario(obstacles=(box,))
    line = bezga.Planner(PAPER, scene, bezga.GAConfig(objective=objective)).straight_line()
    assert line.clearance < 0
    assert line.status == "not-found"
    assert "closest approach" in line.reason and "safe distance 0.05 m" in line.reason


@pytest.fixture(scope="module")
def wrist_crossing():
    """An order-3 path through the wrist singularity: planned with the margin rule off (paper-limited,
    the seed's obstacle case), its wrist margin below the default minimum."""
    limited = bezga.Robot.preset("paper-limited")
    scene = bezga.Scenario(obstacles=(bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)),), min_wrist_margin=0.0)
    ga = bezga.GAConfig(population=30, generations=25, seed=1, objective="executable")
    free = bezga.Planner(limited, scene, ga).plan(3)
    assert free.status == "executable", free.reason
    assert free.wrist_margin < bezga.Scenario().min_wrist_margin
    return limited, dataclasses.replace(scene, min_wrist_margin=bezga.Scenario().min_wrist_margin), free


@pytest.mark.parametrize("objective", ["paper", "executable"])
def test_a_path_through_the_wrist_singularity_is_never_executable(wrist_crossing, objective):
    limited, scene, free = wrist_crossing
    r = bezga.Planner(limited, scene, bezga.GAConfig(objective=objective)).evaluate(free.control_points)
    assert r.coverage == 1 and r.within_precision and r.clearance >= scene.safe_distance
    assert r.status == "not-found"
    assert f"wrist margin {r.wrist_margin:.3f} at point {r.wrist_margin_index}, minimum 0.0005" in r.reason
    with pytest.raises(ValueError, match="status is 'not-found'"):
        r.trajectory(limited)


def test_the_executable_objective_does_not_stop_on_a_wrist_crossing(wrist_crossing):
    limited, scene, free = wrist_crossing
    # The same run with the rule on passes the crossing path by and returns one that keeps the margin.
    r = bezga.Planner(
        limited, scene, bezga.GAConfig(population=30, generations=25, seed=1, objective="executable")
    ).plan(3)
    assert r.status == "executable", r.reason
    assert r.wrist_margin >= scene.min_wrist_margin and not np.array_equal(r.control_points, free.control_points)


def test_the_seed_objective_gets_a_status_from_the_analysis_of_its_path():
    r = bezga.Planner(PAPER, bezga.Scenario(points=200), bezga.GAConfig(generations=5, population=20)).plan(3)
    assert r.status in bezga.result.STATUSES and r.reason
    report = r.analyse(PAPER)
    assert r.coverage == report.coverage and r.best_branch == report.best_branch
    assert (r.status == "executable") == (report.executable and r.wrist_margin >= r.min_wrist_margin)


def test_an_executable_result_gives_its_trajectory():
    r = bezga.Planner(PAPER, bezga.Scenario(), bezga.GAConfig(objective="executable")).plan(3)
    assert r.status == "executable", r.reason
    assert r.reason.startswith("executable:")
    assert r.wrist_margin >= r.min_wrist_margin and r.within_precision and r.coverage == 1
    traj = r.trajectory(PAPER)
    assert not traj.unsafe and traj.status == "executable"


def _tool_rotation_error(robot, traj, rotation) -> float:
    """The largest angle (rad) between the tool's rotation along the trajectory and the planned one."""
    worst = 0.0
    for q in traj.q[:: max(1, len(traj.q) // 50)]:
        pose = robot.fk(q)
        delta = np.asarray(pose)[:3, :3].T @ rotation
        worst = max(worst, math.acos(max(-1.0, min(1.0, (np.trace(delta) - 1) / 2))))
    return worst


@pytest.mark.parametrize(
    "preset, rpy, start, goal",
    [
        ("kuka-kr6-r700-sixx", (math.pi, 0.0, 0.0), (0.45, -0.15, 0.35), (0.45, 0.15, 0.35)),
        ("abb-irb2400", (0.0, 0.4, 0.0), (0.9, -0.2, 0.9), (0.9, 0.2, 0.9)),
    ],
)
def test_trajectory_holds_the_planned_orientation_without_scenario(preset, rpy, start, goal):
    robot = bezga.Robot.preset(preset)
    scene = bezga.Scenario(start=start, goal=goal, rpy=rpy, points=200)
    line = bezga.Planner(robot, scene, bezga.GAConfig(objective="executable")).straight_line()
    assert line.scenario == scene and line.status == "executable", line.reason
    traj = line.trajectory(robot)  # no scenario=: the result's own orientation
    rotation = bezga.rotation_from_rpy(rpy)
    assert _tool_rotation_error(robot, traj, rotation) < math.radians(0.5)


def test_the_old_names_still_work_with_a_deprecation_warning(infeasible_order4):
    with pytest.warns(DeprecationWarning, match="verdict"):
        assert infeasible_order4.verdict == "infeasible"
    report = infeasible_order4.analyse(PAPER, infeasible_order4.scenario)  # its own: accepted silently
    assert report.coverage == infeasible_order4.coverage
    with pytest.warns(DeprecationWarning, match="scenario"):
        other = infeasible_order4.analyse(PAPER, bezga.Scenario())
    assert math.isinf(other.arm_clearance)  # analysed without the box, as asked


def test_status_names_come_from_the_core():
    assert bezga.result.STATUSES == ("executable", "infeasible", "not-found")
    with pytest.raises(ValueError, match="status must be one of"):
        bezga.Planner(PAPER, bezga.Scenario(points=50)).straight_line().__class__(
            **{**vars(bezga.Planner(PAPER, bezga.Scenario(points=50)).straight_line()), "status": "yes"}
        )


def test_min_wrist_margin_is_checked():
    with pytest.raises(ValueError, match="min_wrist_margin must be between 0 and 1"):
        bezga.Scenario(min_wrist_margin=1.5)


def test_the_run_writes_no_trajectory_for_a_result_that_is_not_executable(infeasible_order4):
    from bezga.commands.runs import trajectory_for

    assert trajectory_for(infeasible_order4, PAPER, infeasible_order4.scenario) is None
