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


# -- hypothesis profiles (tests/python/test_fuzz.py; docs/reliability.md) -----------------------------
# "ci" (the default): derandomized, so every run tries the same examples, and small enough that
# test_fuzz.py takes about half a minute on two cores. "long": random, 50x the examples, with the
# example database so that failures found once are retried first. Pick one with BEZGA_FUZZ_PROFILE:
#   BEZGA_FUZZ_PROFILE=long python -m pytest tests/python/test_fuzz.py
import os as _os  # noqa: E402

from hypothesis import HealthCheck as _HealthCheck  # noqa: E402
from hypothesis import settings as _settings  # noqa: E402

_settings.register_profile("ci", max_examples=250, derandomize=True, database=None, deadline=None, print_blob=True,
                           suppress_health_check=[_HealthCheck.too_slow])
_settings.register_profile("long", max_examples=3000, deadline=None, print_blob=True,
                           suppress_health_check=[_HealthCheck.too_slow])
_settings.load_profile(_os.environ.get("BEZGA_FUZZ_PROFILE", "ci"))
