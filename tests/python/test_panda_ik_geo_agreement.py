"""The Panda's IK at a held joint 7 gives ik-geo's solution sets (the outside reference, PyPI `ik-geo`):
the same number of exact solutions on every pose and the same solutions within 1e-9 rad.

The comparison is the benchmark's own (bench/bench_panda_ik.py: the 6R chain at the pose's q7, reversed,
is ik-geo's `spherical_two_intersecting`), on fewer poses and through the Python API (the Panda URDF's
``RedundantRobot.ik(T, redundancy=q7)``); the benchmark runs 10^5 and records them in bench/RESULTS.md.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

import bezga

pytest.importorskip("ik_geo")  # in the test extra; the skip is for a checkout installed without it
ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
import bench_panda_ik  # noqa: E402

PANDA = bezga.RedundantRobot.from_urdf(ROOT / "examples/robots/non-spherical/panda.urdf")
POSES = 300
TOLERANCE = 1e-9  # rad, each joint modulo 2 pi


def test_the_benchmarks_franka_table_is_the_urdf_arm():
    q = np.random.default_rng(5).uniform(PANDA.lower, PANDA.upper, size=(20, 7))
    for row in q:
        np.testing.assert_allclose(bench_panda_ik.frames(row)[1], PANDA.fk(row), atol=1e-12, rtol=0)


def test_the_panda_at_a_held_joint_7_has_ik_geos_solutions():
    q = np.random.default_rng(25).uniform(PANDA.lower, PANDA.upper, size=(POSES, 7))
    counts = {4: 0, 8: 0}
    for row in q:
        pose = PANDA.fk(row)
        robot, rf = bench_panda_ik.reversed_robot(row[6])
        theirs = bench_panda_ik.ik_geo_solutions(robot, *bench_panda_ik.ik_geo_input(pose, rf))
        angles, _ = PANDA.ik(pose, redundancy=row[6])
        reachable = PANDA.ik_details(pose, redundancy=row[6]).reachable
        ours = angles[reachable][:, :6]
        assert bench_panda_ik.distinct(ours, TOLERANCE) == len(ours), row  # no branch twice
        assert len(ours) == bench_panda_ik.distinct(theirs, TOLERANCE), (row, len(ours), len(theirs))
        assert bench_panda_ik.covered(ours, theirs, TOLERANCE) and bench_panda_ik.covered(theirs, ours, TOLERANCE), row
        counts[len(ours)] = counts.get(len(ours), 0) + 1
    assert counts[4] > 0 and counts[8] > 0, counts  # both kinds of pose were met
