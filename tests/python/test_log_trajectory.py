"""The arm in the MCAP log: /trajectory round trip, Foxglove transforms, link capsules and joint states."""

from __future__ import annotations

import json

import numpy as np
import pytest
from mcap.reader import make_reader

import bezga
from bezga.io.log import (
    ARM_FRAMES,
    TRAJECTORY_CHANNELS,
    link_capsules_in_frames,
    read_log,
    read_trajectory,
    schema_text,
    write_log,
)

ROBOT = bezga.Robot.preset("paper-limited")
BOX = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))
SCENARIO = bezga.Scenario(start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), obstacles=(BOX,))
GA = bezga.GAConfig(population=30, generations=25, seed=1, objective="executable")


@pytest.fixture(scope="module")
def logged(tmp_path_factory):
    result = bezga.Planner(ROBOT, SCENARIO, GA).plan(3)
    trajectory = result.trajectory(ROBOT, scenario=SCENARIO, rate=100)
    path = write_log(
        tmp_path_factory.mktemp("log") / "arm.mcap",
        result,
        robot=ROBOT,
        scenario=SCENARIO,
        ga=GA,
        trajectory=trajectory,
    )
    return path, result, trajectory


def messages(path, topic):
    with open(path, "rb") as stream:
        return [(m.log_time, json.loads(m.data)) for _, c, m in make_reader(stream).iter_messages(topics=[topic])]


def pose(transform) -> np.ndarray:
    t, r = transform["translation"], transform["rotation"]
    x, y, z, w = r["x"], r["y"], r["z"], r["w"]
    out = np.eye(4)
    out[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    out[:3, 3] = t["x"], t["y"], t["z"]
    return out


def test_read_back_the_trajectory_exactly(logged):
    path, result, trajectory = logged
    assert read_log(path) == result
    assert bezga.read_trajectory(path) == trajectory
    back = read_trajectory(path)
    assert back.q.tobytes() == trajectory.q.tobytes() and back.duration == trajectory.duration


def test_a_log_without_trajectory_has_none(tmp_path):
    result = bezga.Planner(ROBOT, SCENARIO, GA).straight_line()
    path = write_log(tmp_path / "plain.mcap", result, robot=ROBOT, scenario=SCENARIO, ga=GA)
    assert read_trajectory(path) is None


def test_transforms_at_time_t_are_the_robots_frames(logged):
    path, _, trajectory = logged
    transforms = messages(path, "/arm/transforms")
    joints = messages(path, "/arm/joints")
    assert len(transforms) == len(joints) == len(trajectory.t)
    start = transforms[0][0]
    for k in (0, len(transforms) // 3, len(transforms) // 2, len(transforms) - 1):
        log_time, message = transforms[k]
        assert log_time - start == round(trajectory.t[k] * 1e9)  # log time = trajectory time
        assert message["transforms"][0]["timestamp"] == {"sec": log_time // 10**9, "nsec": log_time % 10**9}
        chain = [(m["parent_frame_id"], m["child_frame_id"]) for m in message["transforms"]]
        assert chain == list(zip(("base",) + ARM_FRAMES[:-1], ARM_FRAMES))
        world = np.eye(4)
        composed = []
        for m in message["transforms"]:
            world = world @ pose(m)
            composed.append(world)
        expected = list(ROBOT.frames(trajectory.q[k])[1:]) + [ROBOT.fk(trajectory.q[k])]
        np.testing.assert_allclose(composed, expected, atol=1e-12)
        state = joints[k][1]
        assert [j["name"] for j in state["joints"]] == [f"joint{j}" for j in range(1, 7)]
        np.testing.assert_array_equal([j["position"] for j in state["joints"]], trajectory.q[k])
        np.testing.assert_array_equal([j["velocity"] for j in state["joints"]], trajectory.qd[k])
        np.testing.assert_array_equal([j["acceleration"] for j in state["joints"]], trajectory.qdd[k])


def test_links_are_capsules_fixed_in_their_frames(logged):
    path, _, trajectory = logged
    ((_, update),) = messages(path, "/arm/links")
    entities = {e["id"]: e for e in update["entities"]}
    assert set(entities) == {f"link{i}" for i in range(1, 7)}
    for i, radius in enumerate(ROBOT.link_radii, start=1):
        e = entities[f"link{i}"]
        assert e["frame_id"] == f"link{i}" and e["frame_locked"]
        pieces = link_capsules_in_frames(ROBOT)[i - 1]
        assert len(e["spheres"]) == 2 * len(pieces)
        assert all(s["size"]["x"] == pytest.approx(2 * radius) for s in e["spheres"])
        assert len(e["cylinders"]) == sum(np.linalg.norm(b - a) > 0 for a, b in pieces)
    # The pieces in the link frames land where capsules.hpp puts them: o_{i-1} -> o_{i-1} + d_i z_{i-1} -> o_i.
    q = trajectory.q[len(trajectory.t) // 2]
    frames = ROBOT.frames(q)
    for i, pieces in enumerate(link_capsules_in_frames(ROBOT), start=1):
        ends = [(frames[i] @ np.append(p, 1))[:3] for piece in pieces for p in piece]
        np.testing.assert_allclose(ends[0], frames[i - 1][:3, 3], atol=1e-12)
        np.testing.assert_allclose(
            ends[-1], frames[i][:3, 3] if (ROBOT.a[i - 1] or ROBOT.d[i - 1]) else frames[i - 1][:3, 3], atol=1e-12
        )


def test_trajectory_messages_validate_against_their_pinned_schemas(logged):
    jsonschema = pytest.importorskip("jsonschema")
    path, _, _ = logged
    with open(path, "rb") as stream:
        seen = list(make_reader(stream).iter_messages())
    topics = {c.topic: s.name for s, c, _ in seen}
    assert {t: topics[t] for t in TRAJECTORY_CHANNELS} == TRAJECTORY_CHANNELS
    checked = set()
    for schema, channel, message in seen[::7] + [m for m in seen if m[1].topic in ("/trajectory", "/arm/links")]:
        assert schema.data == schema_text(schema.name)
        jsonschema.Draft202012Validator(json.loads(schema.data)).validate(json.loads(message.data))
        checked.add(channel.topic)
    assert set(TRAJECTORY_CHANNELS) <= checked


# -- the pinned Foxglove schemas against Foxglove's own definitions -------------------------------------


def _protobuf_fields(descriptor) -> dict:
    """Field name -> nested field names (None for a scalar), from a protobuf message descriptor."""
    out = {}
    for f in descriptor.fields:
        if f.message_type is None:
            out[f.name] = None
        elif f.message_type.full_name in ("google.protobuf.Timestamp", "google.protobuf.Duration"):
            out[f.name] = {"sec": None, "nsec": None}  # Foxglove's JSON spelling of seconds, nanos
        else:
            out[f.name] = _protobuf_fields(f.message_type)
    return out


def _json_fields(schema: dict) -> dict:
    if schema.get("type") == "array":
        schema = schema["items"]
    out = {}
    for name, sub in schema.get("properties", {}).items():
        inner = sub["items"] if sub.get("type") == "array" else sub
        out[name] = _json_fields(inner) if inner.get("type") == "object" else None
    return out


@pytest.mark.parametrize("name", ["FrameTransforms", "JointStates", "SceneUpdate"])
def test_pinned_foxglove_schemas_have_the_official_field_names(name):
    module = pytest.importorskip(
        f"foxglove_schemas_protobuf.{name}_pb2", reason="foxglove-schemas-protobuf (the test extra) is not installed"
    )
    official = _protobuf_fields(getattr(module, name).DESCRIPTOR)
    pinned = _json_fields(json.loads(schema_text(f"foxglove.{name}")))

    def compare(a, b, where):
        # Every official field is in the pinned schema with the same nesting; the pinned one (from a newer
        # foxglove-sdk) may carry fields added since (message_id, lineage).
        missing = set(a) - set(b)
        assert not missing, f"{where}: {sorted(missing)} missing from the pinned schema"
        for key, sub in a.items():
            if sub is not None:
                assert b[key] is not None, f"{where}.{key} is a message in Foxglove's schema"
                compare(sub, b[key], f"{where}.{key}")

    compare(official, pinned, f"foxglove.{name}")
    if name != "SceneUpdate":  # the two pinned for the arm channels match field for field
        assert set(pinned) == set(official)


def test_a_trajectory_too_long_for_the_budget_draws_the_arm_every_kth_sample(logged, tmp_path, monkeypatch):
    from bezga.io.log import format as log

    _, result, _ = logged
    slow = ROBOT.with_joint_speed_limits([0.05] * 6, [0.2] * 6)  # a long, slow motion: many samples
    trajectory = result.trajectory(slow, scenario=SCENARIO, rate=250)
    samples = len(trajectory.t)
    # A budget that holds the samples but not the arm at every one of them.
    monkeypatch.setattr(
        log,
        "LOG_BUDGET_BYTES",
        2**20 + len(result.path) * log.LOG_BYTES_PER_POINT + 4 * samples * log.TRAJECTORY_BYTES_PER_SAMPLE,
    )
    stride = log.arm_stride(samples)
    assert stride > 1, (samples, stride)
    path = write_log(tmp_path / "slow.mcap", result, robot=slow, scenario=SCENARIO, ga=GA, trajectory=trajectory)
    assert path.stat().st_size <= log.LOG_BUDGET_BYTES
    assert read_trajectory(path) == trajectory  # every sample kept in /trajectory
    transforms = messages(path, "/arm/transforms")
    assert len(transforms) == len(range(0, samples, stride)) + (0 if (samples - 1) % stride == 0 else 1)
    start = messages(path, "/trajectory")[0][0]
    assert transforms[-1][0] == start + round(trajectory.t[-1] * 1e9)  # the arm ends where the motion does
    assert len(messages(path, "/arm/joints")) == len(transforms)


def test_a_trajectory_whose_samples_alone_exceed_the_budget_is_refused(logged, tmp_path, monkeypatch):
    from bezga.io.log import format as log

    _, result, _ = logged
    slow = ROBOT.with_joint_speed_limits([0.05] * 6, [0.2] * 6)
    trajectory = result.trajectory(slow, scenario=SCENARIO, rate=250)
    # Room for the result, not for the trajectory's samples.
    monkeypatch.setattr(log, "LOG_BUDGET_BYTES", 2**20 + len(result.path) * log.LOG_BYTES_PER_POINT + 1000)
    assert len(trajectory.t) * log.TRAJECTORY_BYTES_PER_SAMPLE > log.LOG_BUDGET_BYTES // 2
    with pytest.raises(ValueError, match=r"trajectory: .* samples .* Hz.*lower rate"):
        write_log(tmp_path / "big.mcap", result, robot=slow, scenario=SCENARIO, ga=GA, trajectory=trajectory)
    assert not (tmp_path / "big.mcap").exists()
