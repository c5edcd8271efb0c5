"""The `executable` objective: executable paths on the paper's cases, checked by the independent analysis."""

import dataclasses

import numpy as np
import pytest
from conftest import SEED_A, SEED_B

import bezga

# The seed's Table 5 boxes, corners in order (docs/paper.md reading 7).
TABLE5 = [
    bezga.Box((-0.2, 0.1, -0.3), (0.0, 0.5, 0.6)),
    bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)),
    bezga.Box((-0.1, 0.0, 0.3), (0.4, 0.4, 0.5)),
]
SMALL_GA = dict(population=40, generations=40)


def plan_executable(robot, box, *, threads=0, seed=0, points=200):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=points, obstacles=[box])
    ga = bezga.GAConfig(seed=seed, threads=threads, objective="executable", **SMALL_GA)
    return scene, bezga.Planner(robot, scene, ga).plan(order=3)


def start_clearances(robot, scene):
    """The whole-arm clearance of every valid IK branch at A: no path can do better at its first point."""
    q, valid = robot.ik(
        np.block(
            [[bezga.rotation_from_rpy(scene.rpy), np.array(scene.start)[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]]
        )
    )
    return robot.arm_clearance(q[valid], scene.obstacles)


@pytest.mark.parametrize("box", [0, 1, 2])
def test_executable_objective_on_the_seeds_obstacle_cases(limited, box):
    scene, result = plan_executable(limited, TABLE5[box])
    assert result.objective == "executable"
    if result.status == "infeasible":
        # A moving link within delta of this box on every valid branch at A or B: no path clears it.
        assert result.verdict_code in ("start-in-collision", "goal-in-collision"), result.reason
        assert "on every valid" in result.reason
        assert start_clearances(limited, scene).max() < scene.safe_distance or "at the goal" in result.reason
        return
    assert result.status == "executable", result.reason
    report = result.analyse(limited)  # the independent analysis, not the optimiser's score
    assert report.executable and report.coverage == 1.0
    assert report.tool_clearance >= scene.safe_distance and result.clearance >= scene.safe_distance
    if not result.warnings:
        assert report.arm_clearance >= scene.safe_distance and report.collision_free


def test_executable_objective_is_deterministic_over_threads(limited):
    _, one = plan_executable(limited, TABLE5[1], threads=1, seed=4, points=120)
    _, two = plan_executable(limited, TABLE5[1], threads=2, seed=4, points=120)
    timing = dict(wall_time=0.0, roadmap_time=0.0, threads=0)  # how long, not what
    assert dataclasses.replace(one, **timing) == dataclasses.replace(two, **timing)


def test_goal_rpy_plans_and_its_score_agrees_with_the_analysis(limited):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=150, goal_rpy=(0.0, 0.3, 0.2))
    result = bezga.Planner(limited, scene, bezga.GAConfig(population=20, generations=10, objective="executable")).plan(
        3
    )
    report = result.analyse(limited, scene)
    assert report.best_branch >= 0
    if report.executable:
        assert result.best_fitness >= 1
        np.testing.assert_allclose(
            limited.fk(report.joint_angles[-1])[:3, :3], bezga.rotation_from_rpy((0.0, 0.3, 0.2)), atol=1e-9
        )
    else:
        assert result.best_fitness == report.coverage
    first = report.stretch[0]
    if first == 0:
        np.testing.assert_allclose(limited.fk(report.joint_angles[0])[:3, :3], np.eye(3), atol=1e-9)


def test_a_logged_executable_plan_reads_back_and_reanalyses(tmp_path, limited):
    from bezga.io.log import read_log_bundle, write_log

    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=100, goal_rpy=(0.0, 0.3, 0.2), obstacles=[TABLE5[1]])
    ga = bezga.GAConfig(population=10, generations=3, objective="executable")
    result = bezga.Planner(limited, scene, ga).plan(2)
    path = write_log(tmp_path / "run.mcap", result, robot=limited, scenario=scene, ga=ga)
    bundle = read_log_bundle(path)
    assert bundle.result == result and bundle.scenario == scene and bundle.ga == ga and bundle.robot == limited
    assert bundle.result.analyse(bundle.robot, bundle.scenario) == result.analyse(limited, scene)
