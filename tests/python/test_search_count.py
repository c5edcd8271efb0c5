"""The 1-D search IK's solution count against an independent count (bench/search_count_reference.py:
a NumPy search over joint 4 instead of bezga's joint 1, IK-Geo's decomposition for two
intersecting axes), on the FANUC CRX-10iA and the paper arm with its wrist pulled apart, and ik-geo's
own solvers on the CRX (PyPI `ik-geo`, an optional test extra). The benchmark runs 10^5 poses and
records them in bench/RESULTS.md; these are its comparisons on fewer poses."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import bezga

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
import bench_search_ik  # noqa: E402
import search_count_reference as reference  # noqa: E402

TOLERANCE = 1e-9  # rad, each joint modulo 2 pi
SAMPLES = 720  # the reference's grid on joint 4 (every half degree)


@pytest.fixture(scope="module")
def crx():
    return bezga.Robot.from_urdf(ROOT / "tests" / "data" / "urdf" / "crx10ia.urdf")


def pulled_apart_paper_arm():
    """tests/cpp/test_search_ik.cpp's arm: the paper arm with axis 5 moved 0.02 m along axis 4's
    normal and axis 6 0.05 m along axis 5."""
    paper = bezga.Robot.preset("paper-limited")
    a, d = list(paper.a), list(paper.d)
    a[3], d[4] = 0.02, 0.05
    return bezga.Robot.from_dh(paper.alpha, a, d, paper.lower, paper.upper, paper.offset)


@pytest.mark.parametrize("arm, poses", [("crx", 1000), ("offset paper", 300)])
def test_the_solution_sets_are_the_independent_counts(crx, arm, poses):
    robot = crx if arm == "crx" else pulled_apart_paper_arm()
    q = np.random.default_rng(25).uniform(robot.lower, robot.upper, size=(poses, 6))
    report = bench_search_ik.compare_with_reference(robot, q, SAMPLES, TOLERANCE)
    # A root the reference finds and bezga does not would be a bug of the search.
    assert report.reference_only == 0, report
    # What the reference misses it can say why (a fold or a close pair within one of its samples).
    assert report.bezga_only.get("unexplained", 0) == 0, report
    assert report.same >= 0.99 * poses, report
    assert report.own_found == poses, report  # each pose's own joint vector is among bezga's


def test_the_comparison_finds_a_different_arm():
    """The comparison can fail: the reference's solutions for one arm against bezga's for another."""
    robot = pulled_apart_paper_arm()
    other = bezga.Robot.from_dh(robot.alpha, robot.a, [robot.d[0] + 0.01] + list(robot.d[1:]), robot.lower, robot.upper)
    T = robot.fk(np.random.default_rng(3).uniform(robot.lower, robot.upper, size=(20, 6)))
    theirs = reference.solutions(other, T, SAMPLES)
    ours = [robot.ik_solutions(T[i]) for i in range(len(T))]
    assert not any(reference.matched(ours[i], theirs[i], TOLERANCE).any() for i in range(len(T)))


def test_the_reference_finds_the_ur5es_closed_form_branches():
    """The UR5e's axes 2 and 3 are parallel and its axes 5 and 6 meet, so the reference applies to it
    too: its solutions are the closed form's reachable branches (those away from a singularity
    all found)."""
    robot = bezga.Robot.preset("ur5e")
    T = robot.fk(np.random.default_rng(5).uniform(-np.pi, np.pi, size=(100, 6)))
    theirs = reference.solutions(robot, T, SAMPLES)
    sol = robot.ik_details(T)
    compared = 0
    for i in range(len(T)):
        regular = sol.reachable[i] & (sol.singular[i] == 0)
        assert reference.matched(sol.q[i][regular], theirs[i], TOLERANCE).all()
        assert reference.matched(theirs[i], sol.q[i][sol.reachable[i]], TOLERANCE).all()
        compared += int(regular.sum())
    assert compared >= 0.5 * 8 * len(T)


def test_ik_geo_is_given_the_crx_it_describes(crx):
    """ik-geo's description of the CRX (bench_search_ik.ik_geo_robot) is the arm: its own forward
    kinematics gives bezga's poses. Its 1-D search solvers return no exact solution on this arm
    (bench/RESULTS.md, "The 1-D search's solution count"); every exact one it would return must be
    one of bezga's."""
    pytest.importorskip("ik_geo")  # the test extra; the skip is for a checkout installed without it
    q = np.random.default_rng(7).uniform(crx.lower, crx.upper, size=(200, 6))
    T = crx.fk(q)
    for solver in bench_search_ik.IK_GEO_SOLVERS:
        geo, r6 = bench_search_ik.ik_geo_robot(crx, solver)
        for i in range(5):
            R, t = geo.forward_kinematics(list(q[i]))
            np.testing.assert_allclose(np.asarray(R).T @ r6, T[i, :3, :3], atol=1e-12)
            np.testing.assert_allclose(t, T[i, :3, 3], atol=1e-12)
    geo, r6 = bench_search_ik.ik_geo_robot(crx, "two_parallel")
    for i in range(len(q)):
        exact = bench_search_ik.ik_geo_exact(crx, geo, r6, T[i])
        assert reference.matched(exact, crx.ik_solutions(T[i]), 1e-6).all()
