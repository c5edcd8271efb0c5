import signal

import numpy as np
import pytest

import bezga


def pytest_configure(config):
    """The interrupt tests send SIGINT and SIGTERM, to this process and to children. Started in the
    background of a non-interactive shell (``cmd &``, as scripts and CI runners do), SIGINT is ignored
    from the start, so Python installs no KeyboardInterrupt handler and children inherit the
    ignoring: set the handler here (a handled signal is reset to the default in every child).
    SIGHUP is left as it is (``nohup`` ignores it on purpose); a test of it resets it in its child."""
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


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

_settings.register_profile(
    "ci",
    max_examples=250,
    derandomize=True,
    database=None,
    deadline=None,
    print_blob=True,
    suppress_health_check=[_HealthCheck.too_slow],
)
_settings.register_profile(
    "long", max_examples=3000, deadline=None, print_blob=True, suppress_health_check=[_HealthCheck.too_slow]
)
_settings.load_profile(_os.environ.get("BEZGA_FUZZ_PROFILE", "ci"))
