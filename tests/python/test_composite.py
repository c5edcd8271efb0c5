"""Composite paths: Planner.plan(order, segments=...), C2 chains through the roadmap's
polyline, their shapes, logs and summaries."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_log import synthetic_result, write

import bezga
from bezga.io.log import read_log, summarise_log, write_log

ROBOT = bezga.Robot.preset("paper-limited")

# Query 18 of bench/compare/queries-paper-limited.json: the roadmap finds a corridor, one order-3
# curve does not follow it.
QUERY18 = bezga.Scenario(
    start=(-0.579, 0.155, 0.678),
    goal=(0.051, -0.656, 0.321),
    safe_distance=0.05,
    obstacles=(bezga.Box((-0.506, -0.115, 0.497), (-0.334, -0.054, 0.658)),),
)


def small_ga(threads: int) -> bezga.GAConfig:
    return bezga.GAConfig(objective="executable", population=20, generations=3, seed=446429690, threads=threads)


@pytest.fixture(scope="module")
def chain():
    return bezga.Planner(ROBOT, QUERY18, small_ga(1)).plan(3)


def test_one_curve_is_not_found_and_auto_gives_an_executable_chain(chain):
    one = bezga.Planner(ROBOT, QUERY18, small_ga(1)).plan(3, segments=1)
    assert one.status == "not-found" and one.segments == 1 and one.control_points.shape == (4, 3)
    assert chain.status == "executable", chain.reason
    assert chain.segments > 1 and chain.order == 3
    assert chain.control_points.shape == (chain.segments, 4, 3)
    assert chain.path.shape == (QUERY18.points, 3)
    assert np.array_equal(chain.control_points[1:, 0], chain.control_points[:-1, -1])  # joined
    assert np.array_equal(chain.path[0], QUERY18.start) and np.array_equal(chain.path[-1], QUERY18.goal)
    report = bezga.analyse_path(
        ROBOT, chain.path, rpy=QUERY18.rpy, obstacles=QUERY18.obstacles, safe_distance=QUERY18.safe_distance
    )
    assert report.executable
    assert report.arm_clearance > 0
    assert "segments (C2)" in chain.summary()


def test_two_threads_give_the_same_chain(chain):
    two = bezga.Planner(ROBOT, QUERY18, small_ga(2)).plan(3, segments="auto")
    assert two.segments == chain.segments
    for name in ("control_points", "path", "joint_angles"):
        assert np.array_equal(getattr(two, name), getattr(chain, name), equal_nan=True), name
    assert two.best_fitness == chain.best_fitness


def test_a_fixed_count_is_that_chain(chain):
    fixed = bezga.Planner(ROBOT, QUERY18, small_ga(1)).plan(5, segments=chain.segments)
    assert fixed.segments == chain.segments and fixed.order == 5
    assert fixed.control_points.shape == (chain.segments, 6, 3)
    assert fixed.generations_run == 0


def test_the_seed_objective_keeps_one_curve():
    planner = bezga.Planner(ROBOT, bezga.Scenario(), bezga.GAConfig(population=20, generations=4, threads=1))
    a, b = planner.plan(3), planner.plan(3, segments=1)
    assert dataclasses.replace(a, wall_time=0.0) == dataclasses.replace(b, wall_time=0.0)
    assert a.segments == 1 and a.control_points.shape == (4, 3)
    with pytest.raises(ValueError, match="segments = 3"):
        planner.plan(3, segments=3)


@pytest.mark.parametrize("bad", ["many", "Auto", 0, -1, 257, 2.5, True, None])
def test_bad_segments_raise_naming_the_value(bad):
    planner = bezga.Planner(ROBOT, bezga.Scenario(), bezga.GAConfig(population=4, generations=1))
    with pytest.raises(ValueError, match="segments") as err:
        planner.plan(3, segments=bad)
    assert repr(bad) in str(err.value)


def test_order_below_three_is_refused_for_a_fixed_chain():
    planner = bezga.Planner(ROBOT, QUERY18, small_ga(1))
    with pytest.raises(ValueError, match="order"):
        planner.plan(2, segments=4)


def test_a_planned_chain_logs_and_reads_back(tmp_path, chain):
    path = write_log(tmp_path / "chain.mcap", chain, robot=ROBOT, scenario=QUERY18, ga=small_ga(1))
    back = read_log(path)
    assert back == chain
    assert back.segments == chain.segments and back.control_points.shape == chain.control_points.shape
    assert f"composite path: {chain.segments} segments" in summarise_log(path)


def test_a_synthetic_chain_round_trips_and_one_curve_stays_as_it_was(tmp_path):
    one = synthetic_result(3)
    rng = np.random.default_rng(1)
    composite = dataclasses.replace(one, segments=4, control_points=rng.uniform(-0.5, 0.5, (4, 4, 3)))
    for result in (one, composite):
        back = read_log(write(tmp_path, result, name=f"r{result.segments}.mcap"))
        assert back == result and back.control_points.shape == result.control_points.shape
        assert type(back.segments) is int
    bad = dataclasses.replace(one, segments=2)  # (order + 1, 3) control points with two segments
    with pytest.raises(ValueError, match="control_points has shape"):
        read_log(write(tmp_path, bad, name="bad.mcap"))
