"""A seven-joint arm through the run file and ``bezga plan``: examples/panda-seven-joint.toml (the Panda's
URDF) and an iiwa 14 preset run file; the status and reason the same in the printed line, summary.md, the
log and the trajectory files, the seven joints and joint 7's profile in the log, and the same answer as
RedundantRobot.plan."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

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


def log_messages(path: Path, topic: str) -> list[tuple[int, dict]]:
    with open(path, "rb") as stream:
        return [(m.log_time, json.loads(m.data)) for _, _, m in make_reader(stream).iter_messages(topics=[topic])]


def transform_pose(message: dict) -> np.ndarray:
    t, r = message["translation"], message["rotation"]
    x, y, z, w = r["x"], r["y"], r["z"], r["w"]
    pose = np.eye(4)
    pose[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    pose[:3, 3] = t["x"], t["y"], t["z"]
    return pose


def test_a_seven_joint_log_draws_all_seven_links_on_the_seven_joint_frames(panda_run):
    from bezga.arm_geometry import arm_capsules, seven_joint_capsules_in_link_frames
    from bezga.io.log import SEVEN_JOINT_ARM_FRAMES

    config, run = panda_run
    robot = config.robot
    log = run.out / "logs" / "order3.mcap"
    trajectory = read_trajectory(log)
    transforms = log_messages(log, "/arm/transforms")
    joints = log_messages(log, "/arm/joints")
    assert len(transforms) == len(joints) == len(trajectory.t)
    start = transforms[0][0]
    for k in (0, len(transforms) // 3, len(transforms) - 1):
        log_time, message = transforms[k]
        assert log_time - start == round(trajectory.t[k] * 1e9)
        chain = [(m["parent_frame_id"], m["child_frame_id"]) for m in message["transforms"]]
        assert chain == list(zip(("base",) + SEVEN_JOINT_ARM_FRAMES[:-1], SEVEN_JOINT_ARM_FRAMES))
        assert SEVEN_JOINT_ARM_FRAMES[-2:] == ("link7", "tool")
        world, composed = np.eye(4), []
        for m in message["transforms"]:
            world = world @ transform_pose(m)
            composed.append(world)
        # Every link's frame is the seven-joint FK's frame at this sample, the tool its tool pose.
        q = trajectory.q[k]
        expected = list(robot.frames(q)[1:]) + [robot.fk(q)]
        np.testing.assert_allclose(composed, expected, atol=1e-12, rtol=0)
        assert [j["position"] for j in joints[k][1]["joints"]] == list(q)
    # Seven frame-locked links; links 1-6 are the sub-arm's capsules (its frames are the arm's), link 7 a line.
    ((_, update),) = log_messages(log, "/arm/links")
    entities = {e["id"]: e for e in update["entities"]}
    assert set(entities) == {f"link{i}" for i in range(1, 8)}
    q = trajectory.q[len(trajectory.t) // 2]
    frames = robot.frames(q)
    pieces = seven_joint_capsules_in_link_frames(robot)
    # Links 1-6 carried by the seven-joint frames land on the capsules the core checks (the sub-arm's).
    checked = arm_capsules(robot.sub_arm(), q[:6])
    placed = [
        [(frames[link + 1] @ np.append(p, 1.0))[:3] for p in (piece.a, piece.b)]
        for link, link_pieces in enumerate(pieces[:6])
        for piece in link_pieces
    ]
    np.testing.assert_allclose(placed, checked.ends[0], atol=1e-12, rtol=0)
    assert [p.radius for link in pieces[:6] for p in link] == list(checked.radius)
    for i in range(1, 8):
        e = entities[f"link{i}"]
        assert e["frame_id"] == f"link{i}" and e["frame_locked"]
        if i < 7:
            assert len(e["spheres"]) == 2 * len(pieces[i - 1]) and not e["lines"]
    link7 = entities["link7"]
    assert link7["lines"] and not link7["spheres"] and not link7["cylinders"]
    assert {"key": "clearance", "value": "not checked (counted with the tool)"} in link7["metadata"]
    # Link 7's line runs from frame 6's origin to frame 7's (through o_6 + d_7 z_6) at any configuration.
    ends = [(frames[7] @ np.append([p["x"], p["y"], p["z"]], 1.0))[:3] for p in link7["lines"][0]["points"]]
    np.testing.assert_allclose(ends[0], frames[6][:3, 3], atol=1e-12)
    np.testing.assert_allclose(ends[-1], frames[7][:3, 3], atol=1e-12)


def test_the_seven_joint_arm_channels_keep_within_their_budget_per_sample(panda_run):
    from bezga.io.log import format as log_format

    _, run = panda_run
    with open(run.out / "logs" / "order3.mcap", "rb") as stream:
        sizes: dict[str, list[int]] = {"/arm/transforms": [], "/arm/joints": []}
        for _, channel, message in make_reader(stream).iter_messages(topics=list(sizes)):
            sizes[channel.topic].append(len(message.data))
    per_sample = [a + b for a, b in zip(sizes["/arm/transforms"], sizes["/arm/joints"])]
    assert per_sample and len(sizes["/arm/transforms"]) == len(sizes["/arm/joints"])
    assert max(per_sample) <= log_format.SEVEN_JOINT_ARM_BYTES_PER_SAMPLE  # what arm_stride counts on
    assert log_format.arm_stride(10**6, 7) > log_format.arm_stride(10**6, 6)  # seven joints' larger estimate


def test_the_seven_joint_arm_messages_validate_against_their_pinned_schemas(panda_run):
    jsonschema = pytest.importorskip("jsonschema")
    from bezga.io.log import TRAJECTORY_CHANNELS, schema_text

    _, run = panda_run
    with open(run.out / "logs" / "order3.mcap", "rb") as stream:
        seen = list(make_reader(stream).iter_messages(topics=list(TRAJECTORY_CHANNELS)))
    assert {c.topic: s.name for s, c, _ in seen} == TRAJECTORY_CHANNELS
    for schema, _, message in seen[:9] + seen[-2:]:
        assert schema.data == schema_text(schema.name)
        jsonschema.Draft202012Validator(json.loads(schema.data)).validate(json.loads(message.data))


def test_a_seven_joint_trajectory_is_not_logged_without_its_arm(panda_run, tmp_path):
    from bezga.io.log import write_log

    config, run = panda_run
    log = run.out / "logs" / "order3.mcap"
    bundle = read_log_bundle(log)
    with pytest.raises(TypeError, match="seven_joint_arm must be a bezga.RedundantRobot, got NoneType"):
        write_log(
            tmp_path / "x.mcap",
            bundle.result,
            robot=bundle.robot,
            scenario=bundle.scenario,
            ga=config.ga,
            trajectory=read_trajectory(log),
        )
    assert not (tmp_path / "x.mcap").exists()


def test_bezga_batch_plans_a_seven_joint_arm_as_bezga_plan_does(panda_run, tmp_path):
    import pyarrow.parquet as pq

    from bezga.batch import REDUNDANCY_FIELDS, SEVEN_JOINT_RESULT_FIELDS, run_batch
    from bezga.report.redundancy import redundancy_profile

    config, run = panda_run
    planned = run.results[3]
    s = config.scenario
    table = tmp_path / "queries.csv"
    far = (2.0, 0.0, 0.4)
    rows = ["id,start_x,start_y,start_z,goal_x,goal_y,goal_z,log"]
    rows.append("same," + ",".join(map(repr, (*s.start, *s.goal))) + ",true")
    rows.append("far," + ",".join(map(repr, (*far, *s.goal))) + ",false")
    rows.append('"turned",' + ",".join(map(repr, (*s.start, *s.goal))) + ",false")
    table.write_text("\n".join(rows) + "\n", encoding="utf-8")
    batch = run_batch(table, EXAMPLE, tmp_path / "out", workers=1)
    assert (batch.queries, batch.written, batch.failed) == (3, 3, 1)
    results = pq.read_table(batch.results)
    assert tuple(results.column_names) == SEVEN_JOINT_RESULT_FIELDS
    same, bad, again = results.to_pylist()
    # The same status, reason and joint-7 profile as bezga plan on the same run file.
    assert (same["status"], same["reason"]) == (planned.status, planned.reason) == ("executable", planned.reason)
    assert same["success"] is True and same["error"] is None
    profile = redundancy_profile(planned)
    assert [same[name] for name in REDUNDANCY_FIELDS] == [
        profile.low,
        profile.high,
        profile.largest_step,
        profile.step_limit,
    ]
    assert same["redundancy_min"] == planned.redundancy.min() and same["redundancy_max"] == planned.redundancy.max()
    assert same["fitness"] == planned.plan.best_fitness and same["switches"] == planned.plan.switches
    assert same["coverage"] == planned.analysis.coverage and same["one_branch"] is True
    np.testing.assert_array_equal(np.array(same["control_points"]), planned.plan.control_points)
    assert {k: v for k, v in again.items() if k not in ("id", "time_s", "log")} == {
        k: v for k, v in same.items() if k not in ("id", "time_s", "log")
    }
    # A row that cannot be planned is its error, naming the field, and the batch went on.
    assert bad["status"] == "error" and bad["error"].startswith("scenario.start (2, 0, 0.4) is out of reach")
    assert all(bad[name] is None for name in REDUNDANCY_FIELDS)
    # Its log says the seven-joint status, as bezga plan's does.
    bundle = read_log_bundle(tmp_path / "out" / same["log"])
    assert (bundle.result.status, bundle.result.reason) == (planned.status, planned.reason)
    assert bundle.extra["seven_joint"]["status"] == planned.status and bundle.extra["batch_id"] == "same"
    np.testing.assert_array_equal(np.asarray(bundle.extra["seven_joint"]["redundancy"]), planned.redundancy)
    # A rerun skips every row (the journal holds the seven-joint columns).
    rerun = run_batch(table, EXAMPLE, tmp_path / "out", workers=1)
    assert (rerun.ran, rerun.skipped, rerun.journal_problems) == (0, 3, ())


def test_cancel_running_stops_a_seven_joint_batch_plan_part_way():
    import threading

    from bezga.batch import plan as batch_plan
    from bezga.batch.queries import Query

    config = load_config(EXAMPLE)
    settings = batch_plan.BatchSettings.from_config(config)
    long = dataclasses.replace(settings, ga=dataclasses.replace(settings.ga, generations=100_000))
    s = config.scenario
    query = Query(index=0, id="long", cells={"start": list(s.start), "goal": list(s.goal)})
    outcome: list[BaseException | dict] = []

    def plan() -> None:
        try:
            outcome.append(batch_plan.plan_query(long, query))
        except BaseException as exc:  # noqa: BLE001 (the outcome under test)
            outcome.append(exc)

    worker = threading.Thread(target=plan, daemon=True)
    worker.start()
    while worker.is_alive() and not batch_plan._running:
        worker.join(0.01)
    batch_plan.cancel_running()
    worker.join(300)
    assert not worker.is_alive()
    (got,) = outcome
    assert isinstance(got, batch_plan.Cancelled), got  # not a row: the query runs again next time
