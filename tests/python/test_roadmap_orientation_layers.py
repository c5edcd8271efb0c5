"""The roadmap over orientation layers: a changing orientation (goal_rpy) and a tilt tolerance."""

import math

import numpy as np
from conftest import SEED_A, SEED_B
from scipy.spatial.transform import Rotation, Slerp

import bezga


def resampled_with_rotations(answer, n):
    """The answer's polyline at n points by arc length, each with the rotation of its edge's ends slerped."""
    path = np.asarray(answer.path)
    rotations = np.asarray(answer.orientations).reshape(-1, 3, 3)
    lengths = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    s = np.linspace(0.0, lengths[-1], n)
    points = np.column_stack([np.interp(s, lengths, path[:, k]) for k in range(3)])
    edge = np.clip(np.searchsorted(lengths, s, side="right") - 1, 0, len(path) - 2)
    out = np.empty((n, 3, 3))
    for i, (e, at) in enumerate(zip(edge, s, strict=True)):
        span = lengths[e + 1] - lengths[e]
        t = 0.0 if span <= 0 else min(1.0, (at - lengths[e]) / span)
        out[i] = Slerp([0.0, 1.0], Rotation.from_matrix(rotations[e : e + 2]))(t).as_matrix()
    return points, out


def test_a_changing_orientation_gets_a_path_the_analysis_calls_executable(limited):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, goal_rpy=(0, math.radians(30), 0), points=400)
    answer = bezga.roadmap(limited, scene)
    assert answer.solvable, answer.reason
    assert answer.orientations.shape == (len(answer.path), 9)
    assert np.allclose(answer.orientations[0].reshape(3, 3), np.eye(3), atol=1e-12)
    assert np.allclose(answer.orientations[-1].reshape(3, 3), bezga.rotation_from_rpy((0, math.radians(30), 0)))
    assert "turning from rpy to goal_rpy (30.0 deg)" in answer.reason
    points, rotations = resampled_with_rotations(answer, scene.points)
    report = bezga.analyse_path(limited, points, orientations=rotations, safe_distance=0.0)
    assert report.executable


def test_a_fixed_orientation_has_no_orientations_and_the_same_answer(limited):
    plain = bezga.roadmap(limited, bezga.Scenario(start=SEED_A, goal=SEED_B, rpy=(0.1, 0, 0)))
    same = bezga.roadmap(limited, bezga.Scenario(start=SEED_A, goal=SEED_B, rpy=(0.1, 0, 0), goal_rpy=(0.1, 0, 0)))
    assert plain.orientations.shape == (0, 9)
    assert (same.code, same.reason, same.expanded) == (plain.code, plain.reason, plain.expanded)
    assert np.array_equal(same.path, plain.path)
