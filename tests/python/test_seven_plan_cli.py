"""A seven-joint arm through the run file and ``bezga plan``: examples/panda-seven-joint.toml (the Panda's
URDF) and an iiwa 14 preset run file; the status and reason the same in the printed line, summary.md, the
log and the trajectory files, the seven joints and joint 7's profile in the log, and the same answer as
RedundantRobot.plan."""

import math
from pathlib import Path

import numpy as np
import pytest

import bezga
from bezga.commands.plan import check_plan, run_plan
from bezga.io.config import load_config, parse_config
from bezga.io.log import read_log_bundle, read_trajectory

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "panda-seven-joint.toml"


@pytest.fixture(scope="module")
def panda_run(tmp_path_factory):
    config = load_config(EXAMPLE)
    check_plan(config)
    out = tmp_path_factory.mktemp("panda-seven")
    return config, run_plan(config, out, quiet=True)


def test_the_example_reads_the_panda_as_a_seven_joint_arm():
    config = load_config(EXAMPLE)
    assert isinstance(config.robot, bezga.RedundantRobot)
    assert config.robot.ik_method == "closed form: joint 7 held"


def test_the_example_runs_and_says_one_status_everywhere(panda_run):
    config, run = panda_run
    result = run.results[3]
    assert isinstance(result, bezga.RedundantPlanResult)
    # The same answer as RedundantRobot.plan with the file's settings.
    direct = config.robot.plan(config.scenario, config.ga, 3, config.segments)
    np.testing.assert_array_equal(result.joints, direct.joints)
    assert (result.status, result.reason) == (direct.status, direct.reason)
    assert result.status == "executable", result.reason
    # The printed line, summary.md, the log and the trajectory files.
    line = run.lines[0]
    assert line.startswith(f"order 3: {result.status}") and "trajectory" in line and "7 joints" in line
    summary = run.summary.read_text(encoding="utf-8")
    assert f"| 3 | {result.status} |" in summary and "seven joints" in summary
    log = run.out / "logs" / "order3.mcap"
    assert log in run.logs
    bundle = read_log_bundle(log)
    assert (bundle.result.status, bundle.result.reason) == (result.status, result.reason)
    seven = bundle.extra["seven_joint"]
    assert (seven["status"], seven["reason"]) == (result.status, result.reason)
    np.testing.assert_array_equal(np.asarray(seven["joints"]), result.joints)
    np.testing.assert_array_equal(np.asarray(seven["redundancy"]), result.redundancy)
    traj = read_trajectory(log)
    assert traj.q.shape[1] == 7 and traj.status == result.status
    np.testing.assert_array_equal(traj.q, run.trajectories["order 3"].q)
    names = {p.name for p in run.trajectory_files}
    assert names == {"order3-trajectory.csv", "order3-trajectory.parquet"}
    header = (run.out / "logs" / "order3-trajectory.csv").read_text(encoding="utf-8").splitlines()[0]
    assert "q7" in header.split(",") and "qdd7" in header.split(",")
    for figure in run.figures:
        assert figure.is_file() and figure.stat().st_size > 0
    assert {f.name for f in run.figures} == {"fitness.png", "paths.png", "joint-angles.png"}


def test_a_seven_joint_log_animates_its_arm(panda_run, tmp_path):
    from bezga.viz.animate import animate_log, frame_count

    _, run = panda_run
    log = run.out / "logs" / "order3.mcap"
    path, frames = animate_log(log, tmp_path / "panda.gif", fps=5)
    assert path.is_file() and path.stat().st_size > 0
    assert frames == frame_count(read_trajectory(log).duration, 5)


def test_a_not_executable_seven_joint_run_writes_no_trajectory(tmp_path):
    table = {
        "orders": [2],
        "robot": {"preset": "iiwa14"},
        "scenario": {"start": [0.55, -0.3, 0.45], "goal": [0.5, 0.3, 0.6], "rpy": [math.pi, 0, 0], "points": 120},
        "ga": {"population": 4, "generations": 1, "seed": 1, "objective": "executable"},
    }
    config = parse_config(table, "tiny.toml", base_dir=tmp_path)
    assert isinstance(config.robot, bezga.RedundantRobot) and config.robot.name.startswith("iiwa")
    run = run_plan(config, tmp_path / "out", quiet=True)
    result = run.results[2]
    if result.status == "executable":  # a tiny GA found one after all: then it has its trajectory
        assert "order 2" in run.trajectories
    else:
        assert run.trajectory_files == [] and "no trajectory file" in run.lines[0]
        assert f"| 2 | {result.status} | {result.reason} |" in run.summary.read_text(encoding="utf-8")
        with pytest.raises(ValueError, match=f"status is '{result.status}'"):
            result.trajectory(config.robot)


def test_a_seven_joint_run_file_refuses_its_own_free_rotation_and_other_keys(tmp_path):
    from bezga.io.config import ConfigError

    with pytest.raises(ConfigError, match="scenario.free_axis_rotation must be None for a seven-joint plan"):
        parse_config({"robot": {"preset": "iiwa14"}, "scenario": {"free_axis_rotation": [0.0, 1.0]}}, "x.toml")
    panda = {"urdf": "robots/non-spherical/panda.urdf", "tool": {"xyz": [0.0, 0.0, 0.1], "rpy": [0.0, 0.0, 0.0]}}
    with pytest.raises(ConfigError, match="robot.tool: not allowed with a seven-joint URDF"):
        parse_config({"robot": panda}, "x.toml", base_dir=ROOT / "examples")


def test_bezga_batch_refuses_a_seven_joint_arm_in_words():
    from bezga.batch.plan import BatchSettings

    config = load_config(EXAMPLE)
    with pytest.raises(ValueError, match="'panda' has seven joints; bezga batch plans six-joint robots"):
        BatchSettings.from_config(config)
