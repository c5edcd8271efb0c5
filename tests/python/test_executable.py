"""The executable-path analysis from Python: continuity, orientation, whole-arm clearance, bad input."""

import math
import types

import numpy as np
import pytest
from conftest import SEED_A, SEED_B

import bezga

Q0 = np.array([0.3, -0.6, 0.5, 0.7, 0.9, -0.4])


def rpy_of(rotation):
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return (
        math.atan2(rotation[2, 1], rotation[2, 2]),
        -math.asin(rotation[2, 0]),
        math.atan2(rotation[1, 0], rotation[0, 0]),
    )


def joint_line(robot, q0, joint, delta, n):
    q = np.repeat(q0[None, :], n, axis=0)
    q[:, joint] += delta * np.linspace(0.0, 1.0, n)
    return q, robot.fk(q)


# -- the analysis ---------------------------------------------------------------------------------


def test_smooth_joint_motion_is_executable(limited):
    q, poses = joint_line(limited, Q0, 0, 0.4, 101)
    r = bezga.analyse_path(limited, poses[:, :3, 3], rpy=rpy_of(poses[0]), goal_rpy=rpy_of(poses[-1]))
    assert r.executable and r.coverage == 1.0 and r.stretch == (0, 100)
    assert r.joint_angles.shape == (101, 6) and r.branch_coverage.shape == (8,) and r.clearance.shape == (101,)
    assert r.max_joint_step == pytest.approx(0.02 * 999 / 100)
    # Whatever the best branch, its angles reproduce the path's poses.
    np.testing.assert_allclose(limited.fk(r.joint_angles), poses, atol=1e-9)
    assert r.joint_length <= 0.4 + 1e-9 and r.largest_step <= 0.4 / 100 + 1e-9
    assert r.cartesian_length == pytest.approx(np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1).sum())
    assert math.isinf(r.arm_clearance) and r.arm_clearance_index == -1
    assert r.best_branch_name == bezga.BRANCHES[r.best_branch]
    assert r.summary().startswith("executable; branch ")


def test_step_limit_breaks_every_step_just_below_it(limited):
    q, poses = joint_line(limited, Q0, 0, 0.4, 51)
    points, ends = poses[:, :3, 3], dict(rpy=rpy_of(poses[0]), goal_rpy=rpy_of(poses[-1]))
    assert bezga.analyse_path(limited, points, **ends, max_joint_step=0.008 * (1 + 1e-6)).executable
    below = bezga.analyse_path(limited, points, **ends, max_joint_step=0.008 * (1 - 1e-6))
    assert not below.executable and below.coverage == pytest.approx(1 / 51)


def test_goal_orientation_is_slerped_along_the_path(limited):
    # Joint 6 turns 0.5 rad about the tool axis, so the tool point stays put: only the slerp
    # from rpy to goal_rpy makes the arm move.
    q, poses = joint_line(limited, Q0, 5, 0.5, 60)
    points = poses[:, :3, 3]
    moving = bezga.analyse_path(limited, points, rpy=rpy_of(poses[0]), goal_rpy=rpy_of(poses[-1]))
    assert moving.executable
    np.testing.assert_allclose(limited.fk(moving.joint_angles), poses, atol=1e-9)
    assert moving.joint_length == pytest.approx(0.5, abs=1e-9)
    fixed = bezga.analyse_path(limited, points, rpy=rpy_of(poses[0]))
    assert fixed.executable and fixed.joint_length < 1e-9


def test_arm_clearance_matches_the_fcl_report(limited):
    q, poses = joint_line(limited, Q0, 0, 0.4, 41)
    boxes = [bezga.Box((0.3, -0.3, 0.0), (0.6, 0.3, 0.15)), bezga.Box((-1, -1, -1), (1, 1, -0.9))]
    r = bezga.analyse_path(limited, poses[:, :3, 3], rpy=rpy_of(poses[0]), goal_rpy=rpy_of(poses[-1]), obstacles=boxes)
    fast = limited.arm_clearance(r.joint_angles, boxes)  # closed form
    np.testing.assert_allclose(fast, r.clearance, atol=2e-6)
    assert r.arm_clearance == pytest.approx(fast.min(), abs=2e-6)
    assert r.arm_clearance == r.clearance[r.arm_clearance_index]
    assert isinstance(limited.arm_clearance(r.joint_angles[0], boxes), float)
    assert math.isinf(limited.arm_clearance(r.joint_angles[0]))
    # Thinner links, more clearance: the radii are what the capsules use.
    thin = limited.with_link_radii([0.0] * 6)
    assert (thin.arm_clearance(r.joint_angles, boxes) > fast).all()


# -- between the samples --------------------------------------------------------------------------


def test_coarse_arc_leaves_the_path_between_samples(limited):
    # Joint 0 alone: the joint-space midpoint of a 0.2 rad step lies on the arc about the base
    # axis, off the chord by the sagitta rho (1 - cos 0.1); the orientation is exactly the slerp.
    q, poses = joint_line(limited, Q0, 0, 1.0, 6)
    points, ends = poses[:, :3, 3], dict(rpy=rpy_of(poses[0]), goal_rpy=rpy_of(poses[-1]))
    r = bezga.analyse_path(limited, points, **ends, max_joint_step=0.25)
    sagitta = math.hypot(*points[0, :2]) * (1 - math.cos(0.1))
    assert sagitta > 2e-3
    assert r.coverage == 1.0 and not r.executable and not r.within_precision and r.verdict == "no"
    assert r.position_deviation == pytest.approx(sagitta, abs=1e-9) and 0 <= r.position_deviation_index <= 4
    assert r.orientation_deviation < 1e-9 and r.unresolved_index == -1
    text = r.summary()
    assert text.startswith("not executable: the joint interpolation leaves the path between samples")
    assert f"largest deviation {sagitta * 1000:.3g} mm (points {r.position_deviation_index}-" in text
    assert "limit 1 mm" in text
    from bezga.experiments.summary import _executable_cells  # summary.md's coverage cell says why

    cells = _executable_cells(r, math.nan, types.SimpleNamespace(status="not-found"))
    assert cells[0] == "not-found" and f"1.000 (off between samples: {sagitta * 1000:.2f} mm" in cells[2]
    from bezga.trajectory import executable_joint_path

    with pytest.raises(ValueError, match=r"not executable: between its samples, largest deviation [0-9.]+ mm \(points"):
        executable_joint_path(r)
    loose = bezga.analyse_path(limited, points, **ends, max_joint_step=0.25, position_precision=1.01 * sagitta)
    assert loose.executable and loose.position_precision == 1.01 * sagitta


def test_dense_straight_line_passes_with_its_midpoint_deviation(limited):
    points = np.linspace(SEED_A, SEED_B, 1000)
    r = bezga.analyse_path(limited, points)
    assert r.executable and r.within_precision
    # The deviation at every joint-space midpoint, computed here from the report's angles.
    middle = limited.fk((r.joint_angles[:-1] + r.joint_angles[1:]) / 2)
    gaps = np.linalg.norm(middle[:, :3, 3] - (points[:-1] + points[1:]) / 2, axis=1)
    assert 0 < gaps.max() < 0.01 * r.position_precision
    # The quarters are checked too: at least the midpoints (to rounding), and here no more.
    assert r.position_deviation >= gaps.max() * (1 - 1e-9) and r.position_deviation == pytest.approx(
        gaps.max(), rel=0.01
    )
    assert r.position_deviation_index == int(gaps.argmax())
    assert r.orientation_deviation < 1e-6 and r.deviation_evaluations == 3 * 999
    assert f"largest deviation {r.position_deviation * 1000:.3g} mm" in r.summary()


def test_precisions_are_validated(limited):
    good = np.array([[0.3, 0.0, 0.4], [0.3, 0.1, 0.4]])
    for name in ("position_precision", "orientation_precision"):
        for bad, shown in ((0.0, "0"), (-1e-3, "-0.001")):
            with pytest.raises(ValueError, match=f"{name} must be finite and > 0, got {shown}"):
                bezga.analyse_path(limited, good, **{name: bad})
        for bad in (math.nan, math.inf):
            with pytest.raises(ValueError, match=f"{name} must be finite, got {bad}"):
                bezga.analyse_path(limited, good, **{name: bad})
        with pytest.raises(TypeError, match=f"{name} must be a number"):
            bezga.analyse_path(limited, good, **{name: "1 mm"})
    r = bezga.analyse_path(limited, good)
    assert r.position_precision == 1e-3 and r.orientation_precision == pytest.approx(math.radians(0.5))


def test_link_radii_round_trip_and_presets(tmp_path, limited):
    assert limited.link_radii == [0.08, 0.07, 0.06, 0.05, 0.04, 0.03]
    table = limited.to_dict()
    assert table["link_radii"] == limited.link_radii
    assert bezga.Robot.from_dict(table) == limited
    assert (
        bezga.Robot.from_dh(limited.alpha, limited.a, limited.d, limited.lower, limited.upper).link_radii == [0.0] * 6
    )
    custom = bezga.Robot.from_dh(
        limited.alpha, limited.a, limited.d, limited.lower, limited.upper, link_radii=[0.1] * 6
    )
    assert custom.link_radii == [0.1] * 6 and custom != limited.with_link_radii([0.2] * 6)
    from pathlib import Path

    example = bezga.Robot.from_toml(Path(__file__).parents[2] / "examples" / "robots" / "paper-limited.toml")
    assert example.link_radii == limited.link_radii


def test_bad_input_names_the_field(limited):
    good = np.array([[0.3, 0.0, 0.4], [0.3, 0.1, 0.4]])
    with pytest.raises(ValueError, match="points must have shape"):
        bezga.analyse_path(limited, good[:, :2])
    with pytest.raises(ValueError, match="points must have shape"):
        bezga.analyse_path(limited, good[0])
    with pytest.raises(ValueError, match=r"points must be finite, got nan at index \(1, 2\)"):
        bezga.analyse_path(limited, np.array([[0.3, 0.0, 0.4], [0.3, 0.1, np.nan]]))
    for step in (float("nan"), -0.1, 0.0):
        with pytest.raises(ValueError, match="max_joint_step"):
            bezga.analyse_path(limited, good, max_joint_step=step)
    with pytest.raises(ValueError, match="goal_rpy must be finite"):
        bezga.analyse_path(limited, good, goal_rpy=(0.0, float("nan"), 0.0))
    with pytest.raises(TypeError, match=r"obstacles\[0\] must be a bezga.Box"):
        bezga.analyse_path(limited, good, obstacles=[(0, 0, 0)])
    with pytest.raises(ValueError, match="safe_distance must be at least 0"):
        bezga.analyse_path(limited, good, safe_distance=-1)
    with pytest.raises(ValueError, match=r"robot.link_radii\[2\] \(link 3\) must be finite and at least 0, got -0.01"):
        limited.with_link_radii([0.1, 0.1, -0.01, 0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match="robot.link_radii"):
        limited.with_link_radii([0.1] * 5)
    with pytest.raises(ValueError, match="objective must be 'paper' or 'executable', got 'fastest'"):
        bezga.GAConfig(objective="fastest")
    with pytest.raises(ValueError, match="goal_rpy must be finite"):
        bezga.Scenario(start=SEED_A, goal=SEED_B, goal_rpy=(float("nan"), 0, 0))
    with pytest.raises(ValueError, match=r"q must have shape"):
        limited.arm_clearance([0.0] * 5)
    table = limited.to_dict()
    table["link_radii"] = [0.1, -1, 0, 0, 0, 0]
    with pytest.raises(ValueError, match=r"robot.link_radii: must be six finite numbers >= 0"):
        bezga.Robot.from_dict(table)


def test_run_file_keys_of_the_executable_analysis(limited):
    from bezga.io.config import ConfigError, parse_config

    robot = {**limited.to_dict(), "link_radii": [0.1, 0.1, 0.1, 0.05, 0.05, 0.0]}
    cfg = parse_config({"robot": robot, "ga": {"objective": "executable"}, "scenario": {"goal_rpy": [0.0, 0.2, 0.0]}})
    assert cfg.ga.objective == "executable"
    assert cfg.scenario.goal_rpy == (0.0, 0.2, 0.0) and cfg.scenario.rpy == (0.0, 0.0, 0.0)
    assert cfg.robot.link_radii == [0.1, 0.1, 0.1, 0.05, 0.05, 0.0]
    assert parse_config({}).scenario.goal_rpy is None
    with pytest.raises(ConfigError) as info:
        parse_config(
            {
                "robot": {**robot, "link_radii": [0.1, -0.1, 0, 0, 0, 0]},
                "ga": {"objective": "fast"},
                "scenario": {"goal_rpy": [0.0, 0.2]},
            }
        )
    problems = "\n".join(info.value.problems)
    assert "robot.link_radii: must be six finite numbers >= 0 (metres), got [0.1, -0.1, 0, 0, 0, 0]" in problems
    assert "ga.objective: must be 'paper' or 'executable', got 'fast'" in problems
    assert "scenario.goal_rpy: must have shape (3,), got (2,)" in problems
