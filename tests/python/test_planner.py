import dataclasses
import math
import os
import signal
import threading
import time

import numpy as np
import pytest
from conftest import SEED_A, SEED_B

import bezga

SMALL = dict(population=30, generations=25)


def same_plan(a: bezga.PlanResult, b: bezga.PlanResult) -> bool:
    """Equal in everything but the clock and the thread count."""
    return dataclasses.replace(a, wall_time=0.0, threads=0) == dataclasses.replace(b, wall_time=0.0, threads=0)


@pytest.fixture(scope="module")
def seed_scene():
    return bezga.Scenario(start=SEED_A, goal=SEED_B, points=300)


def test_defaults_are_the_seeds():
    ga = bezga.GAConfig()
    assert (ga.population, ga.generations, ga.crossover, ga.mutation, ga.tournament, ga.elite, ga.bounds) == (
        100,
        200,
        0.89,
        0.05,
        2,
        1,
        0.5517,
    )
    s = bezga.Scenario(start=SEED_A, goal=SEED_B)
    assert (s.points, s.rpy, s.obstacles, s.safe_distance, s.reduction) == (1000, (0.0, 0.0, 0.0), (), 0.05, -1.0)


def test_plan_result_is_consistent_with_an_independent_analysis(limited, seed_scene):
    planner = bezga.Planner(limited, seed_scene, bezga.GAConfig(seed=3, **SMALL))
    r = planner.plan(order=3)
    assert r.order == 3 and r.control_points.shape == (4, 3) and r.path.shape == (300, 3)
    np.testing.assert_allclose(r.control_points[0], SEED_A)
    np.testing.assert_allclose(r.control_points[-1], SEED_B)
    assert np.all(np.abs(r.control_points[1:-1]) <= 0.5517)
    assert r.generations_run == 25 and len(r.fitness_history) == 25 and len(r.mean_fitness_history) == 25
    assert r.best_fitness == r.fitness_history.max()
    assert r.fitness_history[r.best_generation - 1] == r.best_fitness
    assert np.all(r.fitness_history[: r.best_generation - 1] < r.best_fitness)
    assert np.all(np.diff(r.fitness_history) >= 0), "elitism keeps the best"
    assert r.available.shape == (300, 4) and r.available8.shape == (300, 8) and r.available.dtype == bool
    # The same curve analysed afresh gives the same numbers.
    again = planner.evaluate(r.control_points)
    assert again.best_fitness == r.best_fitness
    np.testing.assert_array_equal(again.available8, r.available8)
    # Availability agrees with the survey of the returned path, and fitness with equation (7).
    s = bezga.survey(limited, r.path)
    np.testing.assert_array_equal(s.available8, r.available8)
    assert r.total_available == s.total
    assert r.best_fitness == pytest.approx(s.total / (r.switches + 2))
    # The joint angles along the route reproduce the path.
    ok = ~np.isnan(r.joint_angles).any(axis=1)
    np.testing.assert_allclose(limited.fk(r.joint_angles[ok])[:, :3, 3], r.path[ok], atol=1e-9)


def test_planned_paths_beat_the_straight_line(limited, seed_scene):
    planner = bezga.Planner(limited, seed_scene, bezga.GAConfig(seed=1, **SMALL))
    line = planner.straight_line()
    assert line.order == 1 and line.generations_run == 0
    for order in (2, 3, 4):
        r = planner.plan(order)
        assert r.best_fitness > line.best_fitness and r.switches <= line.switches, order


def test_obstacle_aware_plan_keeps_away_from_the_box(limited):
    # As in the seed's section 4.3, the box is put on the path planned without it.
    free = bezga.Scenario(start=SEED_A, goal=SEED_B, points=300)
    ga = bezga.GAConfig(seed=2, **SMALL)
    plain = bezga.Planner(limited, free, ga).plan(3)
    middle = plain.path[150]
    box = bezga.Box(tuple(middle - 0.05), tuple(middle + 0.05))
    boxed = dataclasses.replace(free, obstacles=(box,))
    near_plain = bezga.Planner(limited, boxed, ga).evaluate(plain.control_points).points_near_obstacles
    aware = bezga.Planner(limited, boxed, ga).plan(3)
    assert near_plain > 0
    assert aware.points_near_obstacles < near_plain
    assert aware.min_clearance.shape == (1,)
    # Clearance reported by FCL agrees with the closed form on the path.
    lo, hi = np.array(box.min), np.array(box.max)
    closed = np.linalg.norm(np.maximum(0, np.maximum(lo - aware.path, aware.path - hi)), axis=1)
    assert aware.min_clearance[0] == pytest.approx(closed.min(), abs=1e-6)
    np.testing.assert_array_equal(aware.near_obstacle, closed <= 0.05 + 1e-12)


def test_same_seed_same_result_for_any_thread_count(limited, seed_scene):
    runs = [bezga.Planner(limited, seed_scene, bezga.GAConfig(seed=7, threads=t, **SMALL)).plan(3) for t in (1, 2, 4)]
    assert runs[0].threads == 1 and runs[1].threads == 2
    assert same_plan(runs[0], runs[1]) and same_plan(runs[0], runs[2])
    other = bezga.Planner(limited, seed_scene, bezga.GAConfig(seed=8, **SMALL)).plan(3)
    assert not np.array_equal(other.control_points, runs[0].control_points)


def test_progress_reports_every_generation_and_can_stop(limited, seed_scene):
    seen = []
    planner = bezga.Planner(limited, seed_scene, bezga.GAConfig(seed=0, **SMALL))
    full = planner.plan(2, progress=lambda g, best, mean: seen.append((g, best, mean)))
    assert [g for g, _, _ in seen] == list(range(1, 26))
    np.testing.assert_array_equal([b for _, b, _ in seen], full.fitness_history)
    partial = planner.plan(2, progress=lambda g, best, mean: g < 4)
    assert partial.interrupted and partial.generations_run == 4
    np.testing.assert_array_equal(partial.fitness_history, full.fitness_history[:4])


def test_cancel_from_another_thread(limited):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=200)
    planner = bezga.Planner(limited, scene, bezga.GAConfig(population=20, generations=100000, seed=0))
    started = threading.Event()
    timer = threading.Thread(target=lambda: (started.wait(), time.sleep(0.05), planner.cancel()))
    timer.start()
    r = planner.plan(2, progress=lambda g, b, m: started.set())
    timer.join()
    assert r.interrupted and 1 <= r.generations_run < 100000


def test_ctrl_c_raises_keyboard_interrupt_with_the_partial_result(limited):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=200)
    planner = bezga.Planner(limited, scene, bezga.GAConfig(population=20, generations=100000, seed=0))
    started = threading.Event()
    sender = threading.Thread(target=lambda: (started.wait(), time.sleep(0.05), os.kill(os.getpid(), signal.SIGINT)))
    sender.start()
    with pytest.raises(KeyboardInterrupt) as info:
        planner.plan(2, progress=lambda g, b, m: started.set())
    sender.join()
    partial = info.value.partial_result
    assert (
        partial.interrupted and partial.generations_run >= 1 and len(partial.fitness_history) == partial.generations_run
    )


def test_an_exception_in_progress_propagates_with_the_partial_result(limited, seed_scene):
    planner = bezga.Planner(limited, seed_scene, bezga.GAConfig(seed=0, **SMALL))

    def progress(g, best, mean):
        if g == 3:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here") as info:
        planner.plan(2, progress=progress)
    assert info.value.partial_result.generations_run == 3


@pytest.mark.parametrize(
    ("make", "error", "match"),
    [
        (lambda: bezga.GAConfig(population=1), ValueError, "population must be at least 2, got 1"),
        (lambda: bezga.GAConfig(generations=0), ValueError, "generations must be at least 1, got 0"),
        (
            lambda: bezga.GAConfig(crossover=1.5),
            ValueError,
            r"crossover must be between 0 and 1, got 1.5",
        ),
        (lambda: bezga.GAConfig(mutation=-0.1), ValueError, "mutation must be between 0 and 1, got -0.1"),
        (lambda: bezga.GAConfig(tournament=101), ValueError, "tournament must be between 1 and population"),
        (lambda: bezga.GAConfig(elite=100), ValueError, "elite must be between 0"),
        (lambda: bezga.GAConfig(bounds=math.nan), ValueError, "bounds must be finite"),
        (lambda: bezga.GAConfig(population=2.5), TypeError, "population must be an integer"),
        (lambda: bezga.GAConfig(mutation_operator="flip"), ValueError, "mutation_operator must be"),
        (lambda: bezga.Scenario(start=SEED_A, goal=SEED_B, points=1), ValueError, "points must be at least 2, got 1"),
        (lambda: bezga.Scenario(start=SEED_A, goal=(0, math.nan, 0)), ValueError, "goal must be finite"),
        (
            lambda: bezga.Scenario(start=SEED_A, goal=SEED_B, safe_distance=-0.1),
            ValueError,
            "safe_distance must be finite and at least 0, got -0.1",
        ),
        (lambda: bezga.Scenario(start=SEED_A, goal=SEED_B, reduction=math.inf), ValueError, "reduction must be finite"),
        (lambda: bezga.Box((0, 0.1, -0.3), (-0.2, 0.5, 0.6)), ValueError, "box: x min 0 is above max -0.2"),
        (
            lambda: bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[(0, 1)]),
            TypeError,
            r"obstacles\[0\] must be a bezga.Box",
        ),
        (lambda: bezga.Scenario(start=(1, 2), goal=SEED_B), ValueError, r"start must have shape \(3,\)"),
    ],
)
def test_bad_settings_name_the_field(make, error, match):
    with pytest.raises(error, match=match):
        make()


def test_bad_plans_name_the_problem(limited, seed_scene):
    planner = bezga.Planner(limited, seed_scene, bezga.GAConfig(**SMALL))
    for order in (0, 11):
        with pytest.raises(ValueError, match=f"order must be between 1 and 10, got {order}"):
            planner.plan(order)
    with pytest.raises(ValueError, match=r"control_points must have shape"):
        planner.evaluate(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="control_points must be finite"):
        planner.evaluate([[0, 0, 0], [0, np.nan, 0], [0.3, -0.1, 0.4]])
    far = bezga.Scenario(start=(1.5, 0.0, 0.4), goal=SEED_B)
    with pytest.raises(ValueError, match=r"start .* out of reach: its wrist centre is [0-9.]+ m beyond"):
        bezga.Planner(limited, far)
    with pytest.raises(TypeError, match="robot must be a bezga.Robot"):
        bezga.Planner("paper", seed_scene)
