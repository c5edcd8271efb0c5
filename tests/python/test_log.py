"""MCAP logs: round trip, plain-reader view, pinned schemas, atomic writes, damaged files."""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

import bezga
from bezga.io.log import CHANNELS, read_log, read_log_bundle, schema_text, summarise_log, write_log

try:
    import jsonschema
except ImportError:  # optional: a structural check stands in
    jsonschema = None

ROBOT = bezga.Robot.preset("paper-limited")
BOXES = (bezga.Box((-0.2, 0.1, -0.3), (0.0, 0.5, 0.6)), bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)))


def synthetic_result(
    seed: int = 0, *, n: int = 120, order: int = 3, generations: int = 12, boxes: int = 2, interrupted: bool = False
) -> bezga.PlanResult:
    """Random but shaped like a planner's result, with a gap (NaN joint angles) and awkward floats."""
    rng = np.random.default_rng(seed)
    available8 = rng.random((n, 8)) < 0.6
    available8[n // 3 : n // 3 + 7] = False  # a gap
    available = bezga.Robot.arm_configurations(available8)
    gap = ~available.any(axis=1)
    configuration = np.where(gap, -1, available.argmax(axis=1)).astype(np.int64)
    joint_angles = rng.uniform(-np.pi, np.pi, (n, 6))
    joint_angles[gap] = np.nan
    best = np.maximum.accumulate(rng.random(generations) * 900.0)
    mean = best * rng.random(generations)
    if generations:
        mean[0] = np.nan  # a generation whose mean could not be formed
    clearance = rng.random(boxes) * 0.3
    if boxes:
        clearance[0] = 0.0
    near = rng.random(n) < 0.1
    return bezga.PlanResult(
        order=order,
        control_points=rng.uniform(-0.5517, 0.5517, (order + 1, 3)),
        path=rng.uniform(-0.6, 0.6, (n, 3)),
        fitness_history=best,
        mean_fitness_history=mean,
        best_fitness=float(best[-1]) if generations else 0.1 + 0.2,
        best_generation=int(np.argmax(best == best[-1]) + 1) if generations else 0,
        generations_run=generations,
        interrupted=interrupted,
        available=available,
        available8=available8,
        total_available=int(available.sum()),
        switches=int(rng.integers(0, 9)),
        gaps=int(gap.sum()),
        feasible=not gap.any(),
        route=np.array([[0, 0, n // 3 - 1], [2, n // 3 + 7, n - 1]], dtype=np.int64),
        route_configuration=configuration,
        joint_angles=joint_angles,
        min_clearance=clearance,
        near_obstacle=near,
        points_near_obstacles=int(near.sum()),
        objective="paper",
        evaluations=int(rng.integers(1, 5000)),
        wall_time=float(rng.random()) * 3.0,
        threads=2,
        seed=2**64 - 1,
    )


def scenario(n: int = 120, boxes: int = 2) -> bezga.Scenario:
    return bezga.Scenario(start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), points=n, obstacles=BOXES[:boxes])


GA = bezga.GAConfig(population=20, generations=12, seed=7)


def write(tmp_path: Path, result: bezga.PlanResult, boxes: int = 2, name: str = "run.mcap", **kwargs) -> Path:
    return write_log(tmp_path / name, result, robot=ROBOT, scenario=scenario(len(result.path), boxes), ga=GA, **kwargs)


def messages(path: Path) -> list[tuple]:
    with open(path, "rb") as stream:
        return list(make_reader(stream).iter_messages(log_time_order=False))


# -- round trip -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "case",
    [
        dict(seed=1),
        dict(seed=2, boxes=0, order=2),
        dict(seed=3, interrupted=True, generations=4),
        dict(seed=4, order=1, generations=0, boxes=0),  # a given path: no generations, empty histories
        dict(seed=5, n=2),
    ],
)
def test_round_trip_is_exact(tmp_path, case):
    result = synthetic_result(**case)
    path = write(tmp_path, result, boxes=case.get("boxes", 2))
    back = read_log(path)
    assert back == result
    assert back.scenario == scenario(len(result.path), case.get("boxes", 2))  # the logged one, from /config
    for f in fields(bezga.PlanResult):
        if f.name == "scenario":
            continue
        a, b = getattr(result, f.name), getattr(back, f.name)
        if isinstance(a, np.ndarray):
            assert b.dtype == {"b": np.dtype(bool), "i": np.dtype(np.int64), "f": np.dtype(np.float64)}[a.dtype.kind], (
                f.name
            )
            assert b.shape == a.shape, f.name
            if a.dtype.kind == "f":  # bit-exact (signed zeros too), NaN where NaN
                nan = np.isnan(a)
                assert np.array_equal(np.isnan(b), nan) and a[~nan].tobytes() == b[~nan].tobytes(), f.name
        else:
            assert type(b) is type(a), f.name


def test_awkward_floats_survive(tmp_path):
    result = synthetic_result(6)
    result.wall_time = 0.1 + 0.2  # not representable in a short decimal
    result.min_clearance = np.array([np.inf, 5e-324])
    result.fitness_history = np.array([-np.inf, np.nan, 1.0000000000000002, -0.0] + [1.0] * 8)
    back = read_log(write(tmp_path, result))
    assert back == result
    assert back.wall_time == 0.1 + 0.2
    assert np.signbit(back.fitness_history[3])


def test_bundle_restores_inputs(tmp_path):
    result = synthetic_result(7)
    extra = {"run": "seed-order3", "orders": (2, 3), "note": np.float64("nan"), "count": np.int64(3)}
    bundle = read_log_bundle(write(tmp_path, result, extra=extra))
    assert bundle.result == result
    assert bundle.robot == ROBOT and bundle.robot.name == "paper-limited"
    assert bundle.scenario == scenario()
    assert bundle.ga == GA
    assert bundle.extra == {"run": "seed-order3", "orders": [2, 3], "note": None, "count": 3}
    assert bundle.run == "complete"
    assert bundle.version == bezga.__version__


def test_interrupted_run_is_a_complete_log_marked_interrupted(tmp_path):
    result = synthetic_result(8, interrupted=True, generations=3)
    path = write(tmp_path, result)
    bundle = read_log_bundle(path)
    assert bundle.run == "interrupted" and bundle.result.interrupted
    assert bundle.result == result
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        ((_, _, message),) = reader.iter_messages(topics=["/result"])
    assert metadata["bezga"]["run"] == "interrupted" and metadata["bezga"]["status"] == result.status
    assert json.loads(message.data)["run"] == "interrupted"  # the file's state; "status" is the plan's
    assert sum(1 for _, channel, _ in messages(path) if channel.topic == "/generation") == 3
    assert read_log_bundle(write(tmp_path, synthetic_result(8), name="done.mcap")).run == "complete"


# -- what other tools see ----------------------------------------------------------------------------


def test_plain_reader_sees_channels_and_schemas(tmp_path):
    result = synthetic_result(9)
    path = write(tmp_path, result)
    seen = messages(path)
    topics = {channel.topic: (schema.name, schema.encoding, channel.message_encoding) for schema, channel, _ in seen}
    assert topics == {topic: (name, "jsonschema", "json") for topic, name in CHANNELS.items()}
    counts = {topic: sum(1 for _, c, _ in seen if c.topic == topic) for topic in CHANNELS}
    assert counts == {"/config": 1, "/scene": 1, "/generation": result.generations_run, "/result": 1}
    for schema, _, _ in seen:
        assert schema.data == schema_text(schema.name)  # the pinned text, as shipped
    times = [m.log_time for _, _, m in seen]
    assert times == sorted(times) and len(set(times)) == len(times)  # file order is log-time order
    generations = [json.loads(m.data) for _, c, m in seen if c.topic == "/generation"]
    assert [g["generation"] for g in generations] == list(range(1, result.generations_run + 1))
    assert [g["best"] for g in generations] == result.fitness_history.tolist()
    assert generations[0]["mean"] is None  # NaN


def test_no_nan_in_any_message(tmp_path):
    path = write(tmp_path, synthetic_result(10))

    def refuse(token):
        raise AssertionError(f"non-JSON constant {token} in a message")

    for _, _, message in messages(path):
        json.loads(message.data, parse_constant=refuse)


def _structural_check(schema: dict, value, where: str = "$") -> None:
    """Required keys and basic types, for machines without jsonschema."""
    kind = schema.get("type")
    if kind == "object":
        assert isinstance(value, dict), where
        for key in schema.get("required", []):
            assert key in value, f"{where}.{key} missing"
        for key, sub in schema.get("properties", {}).items():
            if key in value:
                _structural_check(sub, value[key], f"{where}.{key}")
    elif kind == "array":
        assert isinstance(value, list), where
        for i, item in enumerate(value):
            _structural_check(schema.get("items", {}), item, f"{where}[{i}]")
    elif kind == "number":
        assert isinstance(value, (int, float)) and not isinstance(value, bool), where
    elif kind == "integer":
        assert isinstance(value, int) and not isinstance(value, bool), where
    elif kind == "string":
        assert isinstance(value, str), where
    elif kind == "boolean":
        assert isinstance(value, bool), where


@pytest.mark.parametrize("boxes", [0, 2])
def test_every_message_validates_against_its_pinned_schema(tmp_path, boxes):
    path = write(tmp_path, synthetic_result(11, boxes=boxes), boxes=boxes)
    for schema, _, message in messages(path):
        document, value = json.loads(schema.data), json.loads(message.data)
        if jsonschema is not None:
            validator = jsonschema.Draft202012Validator(document)
            validator.check_schema(document)
            validator.validate(value)
        else:
            _structural_check(document, value)


def test_scene_shows_path_control_points_and_boxes(tmp_path):
    result = synthetic_result(12)
    path = write(tmp_path, result)
    ((_, _, message),) = [m for m in messages(path) if m[1].topic == "/scene"]
    entities = {e["id"]: e for e in json.loads(message.data)["entities"]}
    assert set(entities) == {
        "path",
        "control_points",
        "obstacle_1",
        "obstacle_1_safe_distance",
        "obstacle_2",
        "obstacle_2_safe_distance",
    }
    line = entities["path"]["lines"][0]
    assert len(line["points"]) == len(line["colors"]) == len(result.path)
    red = [c["r"] > 0.5 and c["g"] < 0.5 for c in line["colors"]]
    assert red == (~result.available.any(axis=1)).tolist()
    assert len(entities["control_points"]["spheres"]) == result.order + 1
    assert len(entities["control_points"]["lines"][0]["points"]) == result.order + 1  # the control polygon
    cube, inflated = entities["obstacle_2"]["cubes"][0], entities["obstacle_2_safe_distance"]["cubes"][0]
    assert cube["size"] == pytest.approx({"x": 0.2, "y": 0.2, "z": 0.3})
    assert inflated["size"] == pytest.approx({"x": 0.3, "y": 0.3, "z": 0.4})
    assert inflated["color"]["a"] < cube["color"]["a"]
    stamp = message.log_time
    assert entities["path"]["timestamp"] == {"sec": stamp // 10**9, "nsec": stamp % 10**9}


def test_summary_names_the_essentials(tmp_path):
    result = synthetic_result(13, interrupted=True, generations=5)
    text = summarise_log(write(tmp_path, result))
    for expected in (
        "paper-limited",
        "(-0.1, 0.2, 0.7) -> (0.3, -0.1, 0.4)",
        f"order        {result.order}",
        f"{result.best_fitness:g}",
        f"best generation {result.best_generation}",
        f"{result.total_available} of",
        f"{result.switches} switches",
        f"{result.gaps} gap points",
        "tool clearance box 0 0.0000 m (enters)",
        "box 1",
        "interrupted",
        "5 of 12 generations",
        "wall time",
        "/generation",
        "bezga.Generation",
        "5 messages",
        "foxglove.SceneUpdate",
    ):
        assert expected in text, expected


# -- writing safely -------------------------------------------------------------------------------------


def test_failure_midway_leaves_no_file(tmp_path, monkeypatch):
    calls = []
    original = Writer.add_message

    def failing(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 3:
            raise OSError("disk full")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(Writer, "add_message", failing)
    target = tmp_path / "run.mcap"
    with pytest.raises(OSError, match="disk full"):
        write_log(target, synthetic_result(14), robot=ROBOT, scenario=scenario(), ga=GA)
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []  # the temporary file is gone too


def test_failure_keeps_an_earlier_log_at_the_same_path(tmp_path, monkeypatch):
    first = synthetic_result(15)
    path = write(tmp_path, first)

    def failing(self, *args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(Writer, "finish", failing)
    with pytest.raises(RuntimeError, match="boom"):
        write(tmp_path, synthetic_result(16))
    assert read_log(path) == first
    assert [p.name for p in tmp_path.iterdir()] == ["run.mcap"]


def test_bad_input_fails_before_any_file(tmp_path):
    target = tmp_path / "run.mcap"
    with pytest.raises(TypeError, match="extra"):
        write_log(target, synthetic_result(17), robot=ROBOT, scenario=scenario(), ga=GA, extra={"f": object()})
    with pytest.raises(TypeError, match="robot must be a bezga.Robot"):
        write_log(target, synthetic_result(17), robot="paper", scenario=scenario(), ga=GA)
    with pytest.raises(TypeError, match="result must be a bezga.PlanResult"):
        write_log(target, {"order": 2}, robot=ROBOT, scenario=scenario(), ga=GA)
    assert list(tmp_path.iterdir()) == []


# -- damaged files ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("damage", ["truncated", "half", "garbage", "empty", "flipped"])
def test_damaged_file_raises_value_error_naming_it(tmp_path, damage):
    path = write(tmp_path, synthetic_result(18))
    data = path.read_bytes()
    flip = data.index(b"\x28\xb5\x2f\xfd") + 64  # inside the first zstd-compressed chunk, wherever it starts
    broken = {
        "truncated": data[:-40],
        "half": data[: len(data) // 2],
        "garbage": b"this is not an MCAP file at all\n" * 10,
        "empty": b"",
        "flipped": data[:flip] + bytes([data[flip] ^ 0xFF]) + data[flip + 1 :],
    }[damage]
    path.write_bytes(broken)
    with pytest.raises(ValueError, match=str(path).replace("\\", "\\\\")):
        read_log(path)


def test_mcap_that_is_not_a_bezga_log(tmp_path):
    from mcap.writer import Writer

    path = tmp_path / "other.mcap"
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start()
        writer.finish()
    with pytest.raises(ValueError, match="not a bezga log"):
        read_log(path)


def test_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        read_log(tmp_path / "nowhere.mcap")


# -- a real plan, once the planner is there ------------------------------------------------------------------


@pytest.mark.skipif(not hasattr(bezga, "Planner"), reason="bezga.Planner not built yet")
def test_real_plan_round_trip(tmp_path):
    ga = bezga.GAConfig(population=20, generations=10, seed=3)
    plan_scenario = bezga.Scenario(start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), points=200, obstacles=BOXES[1:])
    result = bezga.Planner(ROBOT, plan_scenario, ga).plan(2)
    path = write_log(tmp_path / "plan.mcap", result, robot=ROBOT, scenario=plan_scenario, ga=ga)
    bundle = read_log_bundle(path)
    assert bundle.result == result
    assert (bundle.robot, bundle.scenario, bundle.ga) == (ROBOT, plan_scenario, ga)
    assert "order        2" in summarise_log(path)


def test_scene_labels_read_on_light_and_dark_backgrounds():
    from bezga.io.log import LABEL_COLOR

    def luminance(rgb):  # WCAG relative luminance of an sRGB colour
        lin = [c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb]
        return 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]

    def contrast(a, b):
        hi, lo = sorted((luminance(a), luminance(b)), reverse=True)
        return (hi + 0.05) / (lo + 0.05)

    label = LABEL_COLOR[:3]
    assert contrast(label, (1.0, 1.0, 1.0)) >= 3.5  # light theme
    assert contrast(label, (0.07, 0.07, 0.09)) >= 3.5  # dark theme
