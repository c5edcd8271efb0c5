import math

import numpy as np
import pytest
from conftest import SEED_A, SEED_B

import bezga


def test_straight_line_spacing():
    line = bezga.straight_line(SEED_A, SEED_B, 1000)
    assert line.shape == (1000, 3)
    np.testing.assert_allclose(line[0], SEED_A)
    np.testing.assert_allclose(line[-1], SEED_B)
    steps = np.linalg.norm(np.diff(line, axis=0), axis=1)
    np.testing.assert_allclose(steps, steps[0])
    with pytest.raises(ValueError, match="points must be at least 2, got 1"):
        bezga.straight_line(SEED_A, SEED_B, 1)


def test_paper_preset_has_every_configuration_on_the_seed_line(paper):
    # Why: the preset's limits [-pi, pi] are inclusive and every IK angle is wrapped into
    # (-pi, pi], so a branch is valid exactly when it is reachable. With R = I the wrist centre
    # is the tool point lowered by d6; for both shoulders (front and back) its distance from
    # joint 2 stays inside the annulus [|a2 - L3|, a2 + L3], checked here independently.
    line = bezga.straight_line(SEED_A, SEED_B, 1000)
    wrist = line - np.array([0, 0, paper.d[5]])
    rho = np.hypot(wrist[:, 0], wrist[:, 1])
    forearm = math.hypot(paper.a[2], paper.d[3])
    for reach in (rho, -rho):  # front, back
        r = np.hypot(reach - paper.a[0], wrist[:, 2] - paper.d[0])
        assert np.all(r < paper.a[1] + forearm) and np.all(r > abs(paper.a[1] - forearm))
    s = bezga.survey(paper, line)
    assert s.available.all() and s.available8.all()
    assert s.total == 4000 and len(s.unavailable) == 0
    assert s.intervals == [[(0, 999)]] * 4  # 0-based point numbers


def test_paper_limited_survey_has_gaps_that_an_independent_check_confirms(limited):
    line = bezga.straight_line(SEED_A, SEED_B, 1000)
    s = bezga.survey(limited, line)
    assert not s.available.all(), "the limits must cut some configurations"
    # Independent evaluation: the general IK path (not the batch kernel) per point, the pose
    # rebuilt by FK for every reachable branch, and the limits checked here in numpy.
    poses = np.tile(np.eye(4), (len(line), 1, 1))
    poses[:, :3, 3] = line
    details = limited.ik_details(poses)
    q, reachable = details.q, details.reachable
    np.testing.assert_allclose(limited.fk(q[reachable]), poses[np.nonzero(reachable)[0]], atol=1e-9)
    lower, upper = np.array(limited.lower), np.array(limited.upper)
    tol = bezga._core.LIMIT_TOLERANCE
    inside = reachable & np.all((q >= lower - tol) & (q <= upper + tol), axis=2)
    np.testing.assert_array_equal(s.available8, inside)
    np.testing.assert_array_equal(s.available, inside.reshape(-1, 4, 2).any(axis=2))
    assert s.total == int(inside.reshape(-1, 4, 2).any(axis=2).sum())


def test_intervals_are_zero_based_runs():
    assert bezga.runs([True, True, False, True]) == [(0, 1), (3, 3)]
    assert bezga.runs([False, False]) == []
    assert bezga.format_runs([(1, 281), (309, 680)]) == "(1-281), (309-680)"


def test_survey_rejects_bad_input(limited):
    with pytest.raises(ValueError, match=r"points must have shape"):
        bezga.survey(limited, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="points must be finite"):
        bezga.survey(limited, [[0, 0, np.nan]])
    with pytest.raises(ValueError, match="rpy must have shape"):
        bezga.survey(limited, np.zeros((4, 3)), rpy=(0, 0))
    with pytest.raises(TypeError, match="robot must be a bezga.Robot"):
        bezga.survey("paper", np.zeros((4, 3)))


def test_orientation_changes_availability(limited):
    line = bezga.straight_line(SEED_A, SEED_B, 200)
    upright = bezga.survey(limited, line)
    tilted = bezga.survey(limited, line, rpy=(math.pi, 0, 0))
    assert not np.array_equal(upright.available8, tilted.available8)
