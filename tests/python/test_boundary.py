"""The boundary between the C++ core and Python: one name per field end to end, one validator (the
core's), PlanResult read from the bound class without a copy."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

import bezga
from bezga import _core
from bezga.scenario import to_core_ga, to_core_scenario

ROBOT = bezga.Robot.preset("paper-limited")
SMALL = bezga.GAConfig(population=10, generations=3, seed=5, threads=1)


@pytest.fixture(scope="module")
def planned() -> bezga.PlanResult:
    scenario = bezga.Scenario(points=60, obstacles=[bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))])
    return bezga.Planner(ROBOT, scenario, SMALL).plan(3)


# -- one name per field -----------------------------------------------------------------------------


@pytest.mark.parametrize("cls, core", [(bezga.Scenario, _core.Scenario), (bezga.GAConfig, _core.GAConfig)])
def test_every_field_has_the_core_struct_name_and_default(cls, core):
    default = core()
    for f in dataclasses.fields(cls):
        assert hasattr(default, f.name), f"the core's {core.__name__} has no field {f.name}"
        ours, theirs = getattr(cls(), f.name), getattr(default, f.name)
        if f.name == "obstacles":
            assert ours == () and list(theirs) == []
        elif f.name == "goal_rpy":
            assert ours is None and theirs is None
        else:
            np.testing.assert_array_equal(np.asarray(ours), np.asarray(theirs), err_msg=f.name)


def test_the_converters_hand_every_field_over_unchanged():
    box = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))
    scenario = bezga.Scenario(points=77, obstacles=[box], goal_rpy=(0.1, 0.0, 0.0), arc_length=True, reduction=-2.0)
    core = to_core_scenario(scenario)
    assert (core.points, core.arc_length, core.reduction) == (77, True, -2.0)
    assert tuple(core.goal_rpy) == (0.1, 0.0, 0.0)
    assert [(tuple(b.min), tuple(b.max)) for b in core.obstacles] == [(box.min, box.max)]
    ga = bezga.GAConfig(threads=3, objective="executable", mutation_operator="uniform", seed=2**64 - 1, refine=True)
    core_ga = to_core_ga(ga)
    assert (core_ga.threads, core_ga.objective, core_ga.mutation_operator) == (3, "executable", "uniform")
    assert (core_ga.seed, core_ga.refine) == (2**64 - 1, True)
    assert bezga.scenario.OBJECTIVES == ("paper", "executable")


# -- one validator: the core's, with the field named as written ---------------------------------------


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: bezga.GAConfig(population=1), "population must be at least 2, got 1"),
        (lambda: bezga.GAConfig(threads=1025), "threads must be between 0 (0 = OpenMP default) and 1024, got 1025"),
        (lambda: bezga.GAConfig(population=5, tournament=9), "tournament must be between 1 and population (5), got 9"),
        (lambda: bezga.GAConfig(bounds=1e308), "bounds must be at most 8.988465674311579e+307, got 1e+308"),
        (lambda: bezga.GAConfig(objective="fastest"), "objective must be 'paper' or 'executable', got 'fastest'"),
        (lambda: bezga.Scenario(points=1), "points must be at least 2, got 1"),
        (lambda: bezga.Scenario(goal=(0, float("nan"), 0)), "goal must be finite, got (0, nan, 0)"),
        (
            lambda: bezga.Scenario(min_wrist_margin=2.0),
            "min_wrist_margin must be between 0 and 1 (|sin theta5|), got 2",
        ),
        (lambda: bezga.Box((0, 0.1, -0.3), (-0.2, 0.5, 0.6)), "box: x min 0 is above max -0.2"),
    ],
)
def test_the_core_checks_and_the_message_names_the_field_as_written(make, message):
    with pytest.raises(ValueError) as caught:
        make()
    assert str(caught.value) == message


def test_python_keeps_only_what_the_core_cannot_see():
    with pytest.raises(TypeError, match="population must be an integer"):
        bezga.GAConfig(population=2.5)
    with pytest.raises(ValueError, match=r"population must be at most 2147483647, got 2147483648"):
        bezga.GAConfig(population=2**31)
    with pytest.raises(ValueError, match=r"seed must be in \[0, 2\*\*64\)"):
        bezga.GAConfig(seed=-1)
    with pytest.raises(TypeError, match="objective must be a string"):
        bezga.GAConfig(objective=3)
    with pytest.raises(ValueError, match=r"start must have shape \(3,\)"):
        bezga.Scenario(start=(1, 2))


def test_the_core_struct_validates_for_cpp_users_alike():
    core = to_core_scenario(bezga.Scenario())
    core.points = 1
    with pytest.raises(ValueError, match=r"^scenario\.points must be at least 2, got 1$"):
        core.validate()
    ga = to_core_ga(bezga.GAConfig())
    with pytest.raises(ValueError, match=r"^ga\.objective must be 'paper' or 'executable', got 'x'$"):
        ga.objective = "x"


def test_dataclasses_replace_revalidates():
    ga = dataclasses.replace(bezga.GAConfig(), population=40)
    assert ga.population == 40
    with pytest.raises(ValueError, match="elite must be between 0 and population - 1"):
        dataclasses.replace(ga, elite=40)


# -- PlanResult from the bound class ---------------------------------------------------------------------


def test_the_bound_result_has_every_field_of_plan_result():
    names = {f.name for f in dataclasses.fields(bezga.PlanResult)} - {"scenario"}
    bound = {n for n in dir(_core.PlanResult) if not n.startswith("_")}
    assert names == bound


def test_result_arrays_are_read_only_views_of_the_core_result(planned):
    for name in (
        "path",
        "joint_angles",
        "available",
        "available8",
        "near_obstacle",
        "min_clearance",
        "fitness_history",
    ):
        array = getattr(planned, name)
        assert not array.flags.writeable, name
        assert isinstance(array.base, _core.PlanResult), f"{name} is a copy, not a view of the core's result"
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
    assert planned.path.shape == (60, 3) and planned.available.dtype == np.bool_
    assert planned.route.dtype == np.int64 and planned.route_configuration.shape == (60,)
    assert isinstance(planned.warnings, tuple) and planned.status in bezga.result.STATUSES
    assert planned.objective == "paper" and planned.threads == 1 and planned.seed == 5


def test_a_composite_result_views_its_control_points_by_segment():
    scenario = bezga.Scenario(points=80)
    ga = bezga.GAConfig(population=6, generations=2, objective="executable", threads=1)
    result = bezga.Planner(ROBOT, scenario, ga).plan(3, segments=2)
    assert result.segments == 2 and result.control_points.shape == (2, 4, 3)
    np.testing.assert_array_equal(result.control_points[0, -1], result.control_points[1, 0])


def test_a_result_pickles_and_compares_equal(planned):
    back = pickle.loads(pickle.dumps(planned))
    assert back == planned and back.scenario == planned.scenario
    assert back.summary() == planned.summary()
