"""The roadmap's passages made straight through the wrist singularity (docs/roadmap.md), judged by analyse_path."""

import math

import numpy as np
import pytest

import bezga

SIDEWAYS = (0.0, math.pi / 2, 0.0)  # the tool's z axis along world x


def arc_length_resampled(path, count):
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    at = np.concatenate([[0.0], np.cumsum(steps)])
    s = np.linspace(0.0, at[-1], count)
    return np.stack([np.interp(s, at, path[:, k]) for k in range(3)], axis=1)


def test_sideways_query_is_planned_through_the_wrist_singularity(limited):
    # The second query set's query 28 (bench/compare/queries-paper-limited-down.json), no boxes.
    scene = bezga.Scenario(start=(0.461, 0.311, 0.72), goal=(0.672, -0.071, 0.15), rpy=SIDEWAYS)
    before = bezga.roadmap(limited, scene, cross_singularity=False)
    assert before.code == "unresolved" and not before.solvable
    answer = bezga.roadmap(limited, scene)
    assert answer.code == "solvable" and answer.solvable, answer.reason
    assert "through the wrist singularity" in answer.reason
    assert answer.joints.shape == (len(answer.path), 6)
    np.testing.assert_allclose(limited.fk(answer.joints)[:, :3, 3], answer.path, atol=1e-6)  # off-grid vertices too
    report = bezga.analyse_path(limited, arc_length_resampled(answer.path, scene.points), rpy=SIDEWAYS)
    assert report.executable
    assert report.wrist_margin < 1e-3  # it does pass the singularity


def test_cross_singularity_must_be_a_bool(limited):
    with pytest.raises(ValueError, match="cross_singularity"):
        bezga.roadmap(limited, bezga.Scenario(), cross_singularity=1)
