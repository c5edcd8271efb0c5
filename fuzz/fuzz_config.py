"""Coverage-guided fuzzing of the run-file and robot-file parsers with atheris.

Each input is written as ``run.toml`` and as ``robot.toml`` in a private folder, then read by
``bezga.load_config`` (the run file; its ``robot.file`` may name ``robot.toml``, i.e. the input
again) and by ``bezga.Robot.from_toml`` (the robot file). The property: every input either
parses or raises one of the documented errors, ConfigError, ValueError, TypeError or
FileNotFoundError, whose message is non-empty text. Anything else escapes and is a finding;
so are crashes and hangs (libFuzzer's -timeout).

A parsed run file is also checked: its parts are the package's types, and the robot it names
round-trips through to_dict()/from_dict().

Short run (what tests/python/test_fuzz_config.py does in CI, ~10 s):
    python fuzz/fuzz_config.py NEW_DIR fuzz/corpus -max_total_time=10 -seed=1 -timeout=10
Long run (20 minutes, new inputs kept in NEW_DIR, findings written as crash-*):
    python fuzz/fuzz_config.py NEW_DIR fuzz/corpus -max_total_time=1200 -timeout=10 -artifact_prefix=findings/
libFuzzer writes new inputs into the first folder it is given: keep fuzz/corpus second, so the
checked-in seed corpus (examples/*.toml and a few hand-made files) stays as it is.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import atheris

with atheris.instrument_imports(include=["bezga", "tomllib"]):
    import tomllib  # noqa: F401 - instrumented: coverage feedback from the TOML grammar too

    import bezga
    from bezga.io.config import ConfigError, RunConfig, load_config

DOCUMENTED = (ConfigError, ValueError, TypeError, FileNotFoundError)
FOLDER = Path(tempfile.mkdtemp(prefix="bezga-fuzz-"))
RUN_FILE, ROBOT_FILE = FOLDER / "run.toml", FOLDER / "robot.toml"


def check_error(exc: BaseException, what: str) -> None:
    if not isinstance(exc, DOCUMENTED):
        raise exc  # the finding
    message = str(exc)
    if not message.strip():
        raise AssertionError(f"{what} raised {type(exc).__name__} with an empty message")


def check_run(config: RunConfig) -> None:
    assert isinstance(config, RunConfig), type(config)
    assert isinstance(config.robot, bezga.Robot) and isinstance(config.scenario, bezga.Scenario)
    assert isinstance(config.ga, bezga.GAConfig)
    assert config.orders and all(type(o) is int and 1 <= o <= 10 for o in config.orders), config.orders
    assert bezga.Robot.from_dict(config.robot.to_dict()) == config.robot


def test_one_input(data: bytes) -> None:
    RUN_FILE.write_bytes(data)
    ROBOT_FILE.write_bytes(data)
    try:
        check_run(load_config(RUN_FILE))
    except AssertionError:
        raise
    except Exception as exc:  # noqa: BLE001 - sorted into documented and not by check_error
        check_error(exc, "load_config")
    try:
        robot = bezga.Robot.from_toml(ROBOT_FILE)
        assert isinstance(robot, bezga.Robot)
    except AssertionError:
        raise
    except Exception as exc:  # noqa: BLE001
        check_error(exc, "Robot.from_toml")


def main() -> None:
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
