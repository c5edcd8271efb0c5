"""Time-optimal trajectories (TOPP-RA, cpp/include/bezga/trajectory/trajectory.hpp) along planned and given joint paths.

Tolerances: TOPP-RA enforces the limits at the grid points (collocation); the resampling then slows
the motion until every controller sample is within them (to 1e-9, checked here); finite differences
of the output, which a controller interpolating between samples sees, are checked to 1%.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import bezga

ROBOT = bezga.Robot.preset("paper-limited")
BOX = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))  # the seed's order-3 obstacle (Table 5)
SCENARIO = bezga.Scenario(start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), obstacles=(BOX,))
TOLERANCE = 0.01  # relative, see the top of this file


@pytest.fixture(scope="module")
def plan():
    """The seed's order-3 obstacle case planned for an executable path (1000 points)."""
    ga = bezga.GAConfig(population=30, generations=25, seed=1, objective="executable")
    result = bezga.Planner(ROBOT, SCENARIO, ga).plan(3)
    report = result.analyse(ROBOT, SCENARIO)
    assert report.executable, report.summary()
    return result, report


@pytest.fixture(scope="module")
def trajectory(plan):
    return plan[0].trajectory(ROBOT, scenario=SCENARIO)


def bezier(control_points: np.ndarray, s: np.ndarray) -> np.ndarray:
    m = len(control_points) - 1
    weights = np.array([[math.comb(m, i) * x**i * (1 - x) ** (m - i) for i in range(m + 1)] for x in s])
    return weights @ control_points


def test_limits_hold_on_the_samples_and_on_finite_differences(trajectory):
    v, a = ROBOT.max_velocity, ROBOT.max_acceleration
    traj = trajectory
    dt = 1.0 / traj.rate
    assert np.allclose(np.diff(traj.t), dt, rtol=0, atol=1e-12)
    # The samples a controller streams: within the limits to rounding (the guard in trajectory.hpp).
    assert np.all(np.abs(traj.qd) <= v * (1 + 1e-9))
    assert np.all(np.abs(traj.qdd) <= a * (1 + 1e-9))
    # Finite differences of the output: the mean velocity and acceleration over each period.
    assert np.all(np.abs(np.diff(traj.q, axis=0)) / dt <= v * (1 + TOLERANCE))
    assert np.all(np.abs(np.diff(traj.qd, axis=0)) / dt <= a * (1 + TOLERANCE))
    # The reported velocities are the derivatives of the positions (central differences, O(dt^2)).
    central = (traj.q[2:] - traj.q[:-2]) / (2 * dt)
    assert np.abs(central - traj.qd[1:-1]).max() <= 0.01 * v.max()


def test_some_constraint_is_active_almost_everywhere(trajectory):
    traj = trajectory
    usage = np.maximum(np.abs(traj.qd) / ROBOT.max_velocity, np.abs(traj.qdd) / ROBOT.max_acceleration).max(axis=1)
    # Time-optimal, not merely feasible: at 98% of the samples some joint runs at >= 97% of a limit.
    # (The rounding of the duration up to whole periods slows the motion by at most dt / T.)
    assert np.mean(usage >= 0.97) >= 0.98, np.mean(usage >= 0.97)


def test_starts_and_ends_at_rest_on_the_path(plan, trajectory):
    result, report = plan
    traj = trajectory
    assert np.all(traj.qd[0] == 0) and np.all(traj.qd[-1] == 0)
    assert traj.tool_speed[0] == 0 and traj.tool_speed[-1] == 0
    assert traj.duration == traj.t[-1] and traj.duration >= traj.optimal_duration
    # Rounded up to whole periods, and slowed where a sample between grid points would exceed a
    # limit (trajectory.hpp): a small price, stated here.
    assert traj.duration < 1.02 * traj.optimal_duration + 1 / traj.rate + 1e-12
    np.testing.assert_allclose(traj.q[0], report.joint_angles[0], atol=1e-12)
    np.testing.assert_allclose(traj.q[-1], report.joint_angles[-1], atol=1e-12)
    # The tool stays on the Bézier curve: fk(q(t)) against the curve at the same parameter s.
    tool = ROBOT.fk(traj.q)[:, :3, 3]
    error = np.linalg.norm(tool - bezier(result.control_points, traj.s), axis=1)
    assert error.max() <= 1e-4, error.max()
    # And the tool speed it reports is the speed of that point.
    speed = np.linalg.norm(np.diff(tool, axis=0), axis=1) * traj.rate
    middle = (traj.tool_speed[1:] + traj.tool_speed[:-1]) / 2
    assert np.abs(speed - middle).max() <= 0.01 * traj.tool_speed.max()


@pytest.mark.parametrize("rate", [100, 1000])
def test_every_limit_and_rate_gives_a_trajectory_within_its_limits(plan, rate):
    # Over a sweep of limits four decades wide, on the planned path: a trajectory always comes out
    # (the last stage, where the motion must end at rest, once looked uncontrollable at some
    # limits through rounding, and the path was refused as "cannot be followed"), every sample
    # within its limits, and the duration within 2% of TOPP-RA's optimum plus one period.
    q = np.asarray(plan[1].joint_angles)
    for v in (0.01, 0.05, 0.3, 1.0, 3.0):
        for a in (0.01, 0.2, 1.0, 20.0):
            traj = bezga.time_parameterize(ROBOT, q, max_velocity=[v] * 6, max_acceleration=[a] * 6, rate=rate)
            assert np.abs(traj.qd).max() <= v * (1 + 1e-9), (v, a)
            assert np.abs(traj.qdd).max() <= a * (1 + 1e-9), (v, a)
            assert traj.optimal_duration <= traj.duration < 1.02 * traj.optimal_duration + 1 / rate, (v, a)


def test_tool_speed_limit(plan, trajectory):
    result, _ = plan
    cap = 0.5 * trajectory.tool_speed.max()
    slow = result.trajectory(ROBOT, max_tool_speed=cap, scenario=SCENARIO)
    assert slow.tool_speed.max() <= cap * (1 + TOLERANCE)
    assert slow.duration > trajectory.duration


def test_overrides_and_rate(plan, trajectory):
    result, _ = plan
    half = result.trajectory(
        ROBOT,
        max_velocity=ROBOT.max_velocity / 2,
        max_acceleration=ROBOT.max_acceleration / 4,
        rate=1000,
        scenario=SCENARIO,
    )
    assert half.rate == 1000 and np.allclose(np.diff(half.t), 1e-3)
    assert np.all(np.abs(half.qd) <= ROBOT.max_velocity / 2 * (1 + TOLERANCE))
    # Halving every velocity and quartering every acceleration limit exactly doubles the optimal time.
    assert half.optimal_duration == pytest.approx(2 * trajectory.optimal_duration, rel=1e-9)


toppra = pytest.importorskip("toppra", reason="toppra (the test extra) is not installed")


def toppra_duration(q_path: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> float:
    import toppra.algorithm
    import toppra.constraint

    toppra.setup_logging("WARNING")
    s = np.linspace(0.0, 1.0, len(q_path))
    path = toppra.SplineInterpolator(s, q_path)
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.column_stack([-velocity, velocity])),
        toppra.constraint.JointAccelerationConstraint(
            np.column_stack([-acceleration, acceleration]),
            discretization_scheme=toppra.constraint.DiscretizationType.Collocation,
        ),
    ]
    instance = toppra.algorithm.TOPPRA(constraints, path, gridpoints=s, solver_wrapper="seidel")
    _, sd, _ = instance.compute_parameterization(0, 0)  # sddot (N,), sdot (N + 1,), v
    return float(np.sum(2 * np.diff(s) / (sd[1:] + sd[:-1])))


def test_duration_agrees_with_toppra(plan, trajectory):
    _, report = plan
    theirs = toppra_duration(report.joint_angles, ROBOT.max_velocity, ROBOT.max_acceleration)
    assert trajectory.optimal_duration == pytest.approx(theirs, rel=0.02)


def test_duration_agrees_with_toppra_on_a_given_path():
    s = np.linspace(0, 1, 400)
    q = np.column_stack([0.5 * np.sin(3 * s + j) + (j - 2.5) * 0.3 * s for j in range(6)])
    velocity, acceleration = np.full(6, 1.2), np.full(6, 3.0)
    traj = bezga.time_parameterize(ROBOT, q, max_velocity=velocity, max_acceleration=acceleration)
    assert traj.optimal_duration == pytest.approx(toppra_duration(q, velocity, acceleration), rel=0.02)


def test_spline_is_scipys_not_a_knot_spline():
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(3)
    s = np.sort(rng.random(30))
    y = rng.standard_normal((30, 6))
    at = np.linspace(s[0], s[-1], 301)
    value, first, second = bezga._core.cubic_spline(s, y, at)
    reference = CubicSpline(s, y)
    np.testing.assert_allclose(value, reference(at), atol=1e-9)
    np.testing.assert_allclose(first, reference(at, 1), atol=1e-7)
    np.testing.assert_allclose(second, reference(at, 2), atol=1e-5)


# -- input checks ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(max_velocity=[1, 1, 0, 1, 1, 1]), r"max_velocity\[2\]"),
        (dict(max_velocity=[1, 1, 1]), "max_velocity"),
        (dict(max_acceleration=[1, 1, 1, 1, 1, np.nan]), "max_acceleration"),
        (dict(max_tool_speed=-0.1), "max_tool_speed"),
        (dict(max_tool_speed=np.nan), "max_tool_speed"),
        (dict(rate=0), "rate"),
        (dict(rate=math.inf), "rate"),
        (dict(s=np.zeros(20)), "s must increase"),
        (dict(s=np.linspace(0, 1, 5)), "s must have shape"),
    ],
)
def test_bad_limits_name_the_argument(kwargs, match):
    q = np.linspace(0, 1, 20)[:, None] * np.ones(6)
    with pytest.raises(ValueError, match=match):
        bezga.time_parameterize(ROBOT, q, **kwargs)


@pytest.mark.parametrize(
    "q_path, match",
    [
        (np.zeros((1, 6)), "q_path must have shape"),
        (np.zeros((10, 5)), "q_path must have shape"),
        (np.full((10, 6), np.nan), "q_path must be finite"),
    ],
)
def test_bad_joint_path_names_the_argument(q_path, match):
    with pytest.raises(ValueError, match=match):
        bezga.time_parameterize(ROBOT, q_path)


def test_a_path_that_is_not_executable_is_refused():
    seed_line = bezga.Scenario(start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4))
    # A curve whose middle leaves the arm's reach (the inner control point is 3 m out).
    far = bezga.Planner(ROBOT, seed_line, bezga.GAConfig()).evaluate(
        np.array([seed_line.start, (3.0, 0.0, 0.5), seed_line.goal])
    )
    assert not far.analyse(ROBOT, seed_line).executable
    with pytest.raises(ValueError, match="status is 'not-found'"):
        far.trajectory(ROBOT)


# -- robot speed fields -----------------------------------------------------------------------------


def test_robot_speed_fields_and_robot_files(tmp_path):
    v, a = ROBOT.max_velocity, ROBOT.max_acceleration
    assert v.shape == a.shape == (6,)
    np.testing.assert_allclose(np.degrees(v), [156, 156, 156, 330, 330, 615])  # the KR 16-2's (robot.cpp)
    np.testing.assert_allclose(a, 2.5 * v)
    slower = ROBOT.with_joint_speed_limits(v / 2, a / 2)
    np.testing.assert_allclose(slower.max_velocity, v / 2)
    assert slower != ROBOT and bezga.Robot.from_dict(slower.to_dict()) == slower
    with pytest.raises(ValueError, match=r"robot.max_velocity\[1\]"):
        ROBOT.with_joint_speed_limits([1, -1, 1, 1, 1, 1], a)
    with pytest.raises(ValueError, match=r"robot.max_acceleration\[5\]"):
        ROBOT.with_joint_speed_limits(v, [1, 1, 1, 1, 1, 0.0])
    with pytest.raises(ValueError, match=r"robot.max_acceleration must be finite"):
        ROBOT.with_joint_speed_limits(v, [1, 1, 1, 1, 1, math.inf])
    table = ROBOT.to_dict()
    degrees = {
        "unit": "deg",
        "dh": {k: (np.degrees(x).tolist() if k in ("alpha", "offset") else x) for k, x in table["dh"].items()},
        "limits": {k: np.degrees(x).tolist() for k, x in table["limits"].items()},
        "max_velocity": [100, 100, 100, 200, 200, 300],
        "max_acceleration": [250] * 6,
    }
    robot = bezga.Robot.from_dict(degrees)
    np.testing.assert_allclose(np.degrees(robot.max_velocity), [100, 100, 100, 200, 200, 300])
    np.testing.assert_allclose(np.degrees(robot.max_acceleration), 250)
    with pytest.raises(ValueError, match=r"robot.max_velocity: must be 6 finite numbers"):
        bezga.Robot.from_dict({**degrees, "max_velocity": [1, 2, 3]})
