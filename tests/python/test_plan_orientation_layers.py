"""plan() over the roadmap's orientation layers: goal_rpy planned with the slerp fraction as its own curve."""

import math

import numpy as np
import pytest

import bezga

SEED_A, SEED_B = (-0.1, 0.2, 0.7), (0.3, -0.1, 0.4)


@pytest.fixture(scope="module")
def limited():
    return bezga.Robot.preset("paper-limited")


@pytest.fixture(scope="module")
def turned(limited):
    """The paper's A -> B, the tool turning by 30 deg of yaw on the way, planned over the layers."""
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, goal_rpy=(0.0, 0.0, math.radians(30)), points=300)
    ga = bezga.GAConfig(objective="executable", population=30, generations=40, threads=1)
    return scene, bezga.Planner(limited, scene, ga).plan(order=3)


def test_a_changing_orientation_plan_carries_its_fraction_and_rotations(limited, turned):
    scene, result = turned
    assert result.status == "executable", result.reason
    assert result.verdict_code == "solvable"
    assert result.has_own_orientations
    assert result.fraction.shape == (scene.points,) and result.fraction_control_points.shape == (4,)
    assert result.fraction[0] == 0.0 and result.fraction[-1] == 1.0
    assert np.all(np.diff(result.fraction) >= -1e-12), "the orientation turns back"
    np.testing.assert_allclose(result.orientations[0], bezga.rotation_from_rpy(scene.rpy), atol=1e-12)
    np.testing.assert_allclose(result.orientations[-1], bezga.rotation_from_rpy(scene.goal_rpy), atol=1e-12)
    # The analysis (and so trajectory()) follows the planned rotations: the joints' FK gives them.
    report = result.analyse(limited)
    assert report.executable
    for i in range(0, scene.points, 29):
        np.testing.assert_allclose(limited.fk(report.joint_angles[i])[:3, :3], result.orientations[i], atol=1e-6)
    trajectory = result.trajectory(limited)
    np.testing.assert_allclose(limited.fk(trajectory.q[-1])[:3, :3], result.orientations[-1], atol=1e-6)


def test_a_logged_fraction_reads_back(tmp_path, limited, turned):
    from bezga.io.log import read_log_bundle, write_log

    scene, result = turned
    ga = bezga.GAConfig(objective="executable", population=30, generations=40, threads=1)
    path = write_log(tmp_path / "run.mcap", result, robot=limited, scenario=scene, ga=ga)
    bundle = read_log_bundle(path)
    assert bundle.result == result
    assert np.array_equal(bundle.result.fraction, result.fraction)
    assert bundle.result.analyse(limited) == result.analyse(limited)


def test_plan_without_roadmap_is_the_slerp_ga_and_names_a_bad_order(limited, turned):
    scene, _ = turned
    planner = bezga.Planner(limited, scene, bezga.GAConfig(objective="executable", population=10, generations=3))
    alone = planner.plan_without_roadmap(3)
    assert alone.verdict_code == "" and len(alone.fraction) == 0 and not alone.has_own_orientations
    with pytest.raises(ValueError, match="order"):
        planner.plan_without_roadmap(1)
