import numpy as np
import pytest

import bezga

SEED_A = (-0.1, 0.2, 0.7)
SEED_B = (0.3, -0.1, 0.4)


@pytest.fixture(scope="session")
def paper():
    return bezga.Robot.preset("paper")


@pytest.fixture(scope="session")
def limited():
    return bezga.Robot.preset("paper-limited")


def random_joints(robot, n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower, robot.upper, size=(n, 6))
