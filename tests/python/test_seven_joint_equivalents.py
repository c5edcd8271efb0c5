"""The in-limit 2π equivalent on seven-joint arms: the Panda's joint 6 reaches 3.7525 rad, beyond π, so an
IK that only wrapped into (-π, π] would hand out -2.53 for 3.75 (outside [-0.0175, 3.7525]). Without a
reference, every valid branch is within the limits and the configuration itself is among them, for the
seven-joint IK at a held joint 7 and for its six-joint sub-arm (scalar and batch)."""

from pathlib import Path

import numpy as np
import pytest

import bezga

PANDA = bezga.RedundantRobot.from_urdf(Path(__file__).resolve().parents[2] / "examples/robots/non-spherical/panda.urdf")


def beyond_pi_configurations(n: int, seed: int) -> np.ndarray:
    """In-limit Panda configurations with joint 6 in (π, upper]: only their 2π equivalents wrap into (-π, π]."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(PANDA.lower, PANDA.upper, size=(n, 7))
    q[:, 5] = rng.uniform(np.pi + 0.05, PANDA.upper[5] - 0.01, size=n)
    return q


def within_limits(robot, q, tolerance=1e-12) -> np.ndarray:
    return np.all((q >= np.asarray(robot.lower) - tolerance) & (q <= np.asarray(robot.upper) + tolerance), axis=-1)


def test_the_panda_joint_6_reaches_beyond_pi_where_its_wrapped_angle_is_outside_the_limits():
    assert PANDA.upper[5] > np.pi + 0.5  # the configurations below exist
    assert PANDA.upper[5] - 2 * np.pi < PANDA.lower[5]  # and every one's wrapped angle is below the limit


def test_seven_joint_ik_without_reference_hands_out_the_in_limit_equivalent():
    q = beyond_pi_configurations(40, seed=1)
    found = 0
    for k in range(len(q)):
        angles, valid = PANDA.ik(PANDA.fk(q[k]), redundancy=q[k, 6])
        assert within_limits(PANDA, angles[valid]).all(), angles[valid]
        assert (angles[valid, 5] > np.pi).any(), angles[valid]  # the equivalent, not the wrapped angle
        found += np.abs(angles[valid] - q[k]).max(axis=1).min() < 1e-9
    assert found == len(q)


@pytest.mark.parametrize("one_by_one", [True, False], ids=["scalar", "batch"])
def test_the_sub_arm_ik_hands_out_the_in_limit_equivalent(one_by_one):
    sub = PANDA.sub_arm()
    q = beyond_pi_configurations(64, seed=2)[:, :6]
    poses = sub.fk(q)
    if one_by_one:
        got = [sub.ik(pose) for pose in poses]
        angles, valid = np.array([g[0] for g in got]), np.array([g[1] for g in got])
    else:
        angles, valid = sub.ik(poses)
    assert valid.any(axis=1).all()
    assert within_limits(sub, angles[valid]).all(), angles[valid][~within_limits(sub, angles[valid])]
    for k in range(len(q)):
        assert np.abs(angles[k][valid[k]] - q[k]).max(axis=1).min() < 1e-9, k
