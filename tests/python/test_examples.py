"""The runnable Python examples (examples/python/): each runs in a fresh interpreter, in an empty
folder, and prints what it promises."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "python"
EXPECTED = {
    "01_plan_seed_problem.py": ["status: ", "reason: ", "fitness ", "configurations available"],
    "02_analyse_urdf_robot.py": ["robot ", "valid IK branches", "straight line", "clearance of the links"],
    "03_write_log_and_trajectory.py": ["status: executable", "trajectory: ", "wrote run.mcap", "trajectory equal"],
}


def test_every_example_is_checked():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs_and_prints_its_results(name, tmp_path):
    run = subprocess.run(
        [sys.executable, "-W", "error", str(EXAMPLES / name)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    for text in EXPECTED[name]:
        assert text in run.stdout, (text, run.stdout)
    if name.startswith("03"):
        assert (tmp_path / "run.mcap").is_file() and (tmp_path / "run-trajectory.csv").is_file()
