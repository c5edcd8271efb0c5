"""The 1-D search IK (axes 2 and 3 parallel, axes 5 and 6 meeting, no closed form) from Python:
the FANUC CRX-10iA (tests/data/urdf/crx10ia.urdf), every solution on the pose, and a plan on it.
(Its solution count against an independent one: test_search_count.py.)"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import bezga
from bezga.result import STATUSES

ROOT = Path(__file__).resolve().parents[2]
CRX_URDF = ROOT / "tests" / "data" / "urdf" / "crx10ia.urdf"


@pytest.fixture(scope="module")
def crx():
    return bezga.Robot.from_urdf(CRX_URDF)


def wrapped(x):
    return (np.asarray(x) + math.pi) % (2 * math.pi) - math.pi


def test_ik_method_says_it_is_a_search(crx):
    assert crx.ik_method == "1-D search: two intersecting axes"
    assert bezga.Robot.preset("paper-limited").ik_method == "closed form: spherical wrist"


def test_an_arm_with_neither_pair_is_refused_naming_the_missing_search():
    paper = bezga.Robot.preset("paper")
    a, d, alpha = list(paper.a), list(paper.d), list(paper.alpha)
    a[4] = 0.05  # axes 5 and 6 apart
    d[4] = 0.03
    alpha[1] = 0.2  # axes 2 and 3 not parallel
    with pytest.raises(ValueError, match=r"needs a two-dimensional search, which is not built"):
        bezga.Robot.from_dh(alpha, a, d, paper.lower, paper.upper)


def test_round_trip_and_every_solution_on_the_pose(crx):
    q = np.random.default_rng(21).uniform(crx.lower, crx.upper, size=(300, 6))
    poses = crx.fk(q)
    sol = crx.ik_details(poses)
    found = 0
    for i in range(len(q)):
        all_solutions = crx.ik_solutions(poses[i])
        assert 0 < len(all_solutions) <= 16
        reached = crx.fk(all_solutions)
        assert np.abs(reached - poses[i]).max() < 1e-9
        found += np.abs(wrapped(all_solutions - q[i])).max(axis=1).min() < 1e-7
        reachable = sol.reachable[i]
        assert reachable.sum() == min(len(all_solutions), 8)
        assert np.abs(crx.fk(sol.q[i][reachable]) - poses[i]).max() < 1e-9
    assert found == len(q)


def test_a_plan_runs_on_the_search_family(crx):
    # A short move in front of the arm, tool pointing down, few samples and a small GA (every
    # sample costs the scalar search): the planner and its checks run unchanged, and the result's
    # joints meet every sample's pose where its status says executable.
    scene = bezga.Scenario(start=(0.55, -0.15, 0.35), goal=(0.50, 0.15, 0.40), rpy=(math.pi, 0.0, 0.0), points=40)
    result = bezga.Planner(crx, scene, bezga.GAConfig(population=8, generations=3, seed=0)).plan(order=3)
    assert result.status in STATUSES and result.reason is not None, result.status
    q = np.asarray(result.joint_angles)
    assert q.shape == (40, 6)
    if result.status == "executable":
        np.testing.assert_allclose(crx.fk(q)[:, :3, 3], result.path, atol=1e-9)
