"""plan() with the rotation about the tool axis free: the perturbations of the roadmap's fit judged
one by one before the GA's first generation (docs/roadmap.md, "The executable objective's answer")."""

import math

import numpy as np
import pytest

import bezga

# The first query set's query 8 (bench/compare/queries-paper-limited.json): tool up, one box.
START, GOAL, SEED = (0.125, 0.439, 0.906), (-0.007, 0.666, 0.247), 1701223569
BOX = bezga.Box(min=(-0.062, 0.562, 0.659), max=(0.071, 0.637, 0.814))
FREE = (-math.pi, math.pi)


def planned(threads: int):
    robot = bezga.Robot.preset("paper-limited")
    scene = bezga.Scenario(start=START, goal=GOAL, obstacles=[BOX], safe_distance=0.05, free_axis_rotation=FREE)
    config = bezga.GAConfig(
        objective="executable", population=100, generations=100, bounds=1.0, seed=SEED, threads=threads
    )
    return robot, bezga.Planner(robot, scene, config).plan(order=3)


@pytest.fixture(scope="module")
def one_thread():
    return planned(1)


def test_a_perturbation_of_the_fit_is_the_answer_before_a_generation(one_thread):
    robot, result = one_thread
    assert result.status == "executable", result.reason
    assert "a perturbation of the least-squares fit of the roadmap's corridor" in result.reason
    assert result.generations_run == 0
    assert 2 <= result.evaluations < 100  # the fit, then perturbations up to the one taken: less than a generation
    report = result.analyse(robot)
    assert report.executable
    # The tool axis stays up at every sample; only the rotation about it moves.
    axis = robot.fk(np.asarray(report.joint_angles))[:, :3, 2]
    assert np.max(np.linalg.norm(np.cross(axis, [0.0, 0.0, 1.0]), axis=1)) < 1e-9
    assert (axis[:, 2] > 0).all()


def test_the_answer_does_not_depend_on_the_thread_count(one_thread):
    _, result = one_thread
    _, two = planned(2)
    assert two.reason == result.reason
    np.testing.assert_array_equal(two.path, result.path)
    np.testing.assert_array_equal(two.freedom, result.freedom)
