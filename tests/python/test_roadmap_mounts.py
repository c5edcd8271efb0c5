"""The roadmap of an arm mounted anywhere answers as the same arm at the origin for the query in its base frame.

A mount is a rigid transform T (world from base). The query moved by T (A, B, the tool orientation and
the boxes) must get the same verdict and the same path, moved by T, as the original query on the arm at
the origin; so must plan(objective="executable"). Mounts come three ways: Robot.with_base, a run file's
``base = {xyz, rpy}``, and a URDF whose world link is offset (there only the verdict is the same when
the world link turns the arm about, or lifts it along, its first axis: see the test). Boxes stay boxes only under rotations that
map axes onto axes (multiples of 90 degrees), so tilted mounts are tested without boxes.
"""

import math
from pathlib import Path

import numpy as np
import pytest
import tomllib
from conftest import SEED_A, SEED_B

import bezga
from bezga.io.config import parse_config

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SIDE_BOX = bezga.Box((0.12, 0.0, 0.52), (0.2, 0.1, 0.58))  # across the straight line, off the base column
ORDER4_BOX = bezga.Box((-0.1, 0.0, 0.3), (0.4, 0.4, 0.5))  # over the base column and the shoulder

# Queries in the base frame, for the paper-limited arm: the seed's line, with a box across it, with the
# order-4 box, and a tool-down query (query 1 of bench/compare/queries-paper-limited-down.json).
QUERIES = {
    "seed line": bezga.Scenario(start=SEED_A, goal=SEED_B),
    "seed line, side box": bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[SIDE_BOX]),
    "seed line, order-4 box": bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[ORDER4_BOX]),
    "tool down": bezga.Scenario(start=(0.611, -0.102, 0.274), goal=(0.549, -0.384, 0.113), rpy=(math.pi, 0.0, 0.0)),
}


def transform(xyz, rpy) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = bezga.rotation_from_rpy(rpy)
    t[:3, 3] = xyz
    return t


def rpy_of(rotation) -> tuple[float, float, float]:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll); at pitch +-90 deg the roll takes it all."""
    r = np.asarray(rotation)
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if math.hypot(r[0, 0], r[1, 0]) < 1e-9:
        return math.atan2(-r[1, 2], r[1, 1]), pitch, 0.0
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


def carried(scene: bezga.Scenario, t: np.ndarray) -> bezga.Scenario:
    """The scene moved by t (boxes: the box spanned by the moved corners; exact for axis-mapping rotations)."""
    move = lambda p: t[:3, :3] @ np.asarray(p, dtype=float) + t[:3, 3]  # noqa: E731
    boxes = []
    for b in scene.obstacles:
        u, v = move(b.min), move(b.max)
        boxes.append(bezga.Box(tuple(np.minimum(u, v)), tuple(np.maximum(u, v))))
    rpy = rpy_of(t[:3, :3] @ bezga.rotation_from_rpy(scene.rpy))
    return bezga.Scenario(
        start=tuple(move(scene.start)),
        goal=tuple(move(scene.goal)),
        rpy=rpy,
        obstacles=boxes,
        points=scene.points,
        safe_distance=scene.safe_distance,
    )


def assert_same_answer(at_origin, mounted, t, what):
    assert mounted.code == at_origin.code, f"{what}: {mounted.reason}\nat the origin: {at_origin.reason}"
    assert (mounted.solvable, mounted.branch, mounted.clear) == (
        at_origin.solvable,
        at_origin.branch,
        at_origin.clear,
    ), what
    assert len(mounted.warnings) == len(at_origin.warnings), what
    assert mounted.path.shape == at_origin.path.shape, what
    if len(at_origin.path):
        moved = at_origin.path @ t[:3, :3].T + t[:3, 3]
        np.testing.assert_allclose(mounted.path, moved, atol=1e-7, err_msg=what)
        turn = (
            np.remainder(mounted.joints - at_origin.joints + np.pi, 2 * np.pi) - np.pi
        )  # +-pi: the same joint position
        np.testing.assert_allclose(turn, 0.0, atol=1e-5, err_msg=what)
    if math.isfinite(at_origin.clearance):
        assert mounted.clearance == pytest.approx(at_origin.clearance, abs=1e-6), what


def axis_mapping_mounts(count, seed):
    """Random mounts whose rotation maps axes onto axes (floor, ceiling, walls, turned): offsets up to 1.5 m."""
    rng = np.random.default_rng(seed)
    named = [
        ("floor, offset (1.0, 0.5, 0)", (1.0, 0.5, 0.0), (0.0, 0.0, 0.0)),
        ("floor, z 0.8 m", (0.0, 0.0, 0.8), (0.0, 0.0, 0.0)),
        ("ceiling", (0.3, -0.2, 2.2), (math.pi, 0.0, 0.0)),
        ("wall", (-0.8, 0.1, 1.0), (0.0, math.pi / 2, 0.0)),
    ]
    for k in range(count):
        rpy = tuple(float(v) for v in rng.integers(-2, 3, size=3) * (math.pi / 2))
        named.append((f"random mount {k}", tuple(float(v) for v in rng.uniform(-1.5, 1.5, size=3)), rpy))
    return named


def tilted_mounts(count, seed):
    rng = np.random.default_rng(seed)
    named = [("tilted 30 deg", (0.2, 0.4, 0.6), (math.radians(30), 0.0, 0.0))]
    for k in range(count):
        rpy = tuple(float(v) for v in rng.uniform(-math.radians(60), math.radians(60), size=3))
        named.append((f"random tilt {k}", tuple(float(v) for v in rng.uniform(-1.5, 1.5, size=3)), rpy))
    return named


def resampled(polyline, count=1000):
    length = np.r_[0, np.cumsum(np.linalg.norm(np.diff(polyline, axis=0), axis=1))]
    s = np.linspace(0, length[-1], count)
    return np.column_stack([np.interp(s, length, polyline[:, k]) for k in range(3)])


def check_mounts(robot, mounts, queries, mounted_robot=lambda robot, t: robot.with_base(t)):
    for what, xyz, rpy in mounts:
        t = transform(xyz, rpy)
        moved_robot = mounted_robot(robot, t)
        for name, scene in queries.items():
            assert_same_answer(
                bezga.roadmap(robot, scene), bezga.roadmap(moved_robot, carried(scene, t)), t, f"{what}, {name}"
            )


def test_with_base_mounts_answer_as_the_arm_at_the_origin(limited):
    check_mounts(limited, axis_mapping_mounts(4, seed=21), QUERIES)
    free = {name: scene for name, scene in QUERIES.items() if not scene.obstacles}
    check_mounts(limited, tilted_mounts(3, seed=22), free)


@pytest.mark.slow
def test_with_base_mounts_answer_as_the_arm_at_the_origin_many(limited):
    check_mounts(limited, axis_mapping_mounts(40, seed=1021), QUERIES)
    check_mounts(limited, tilted_mounts(40, seed=1022), {n: s for n, s in QUERIES.items() if not s.obstacles})


def run_file_robot(t_xyz, t_rpy):
    """paper-limited written out as a run file's robot table, mounted with base = {xyz, rpy} (rpy in radians)."""
    table = tomllib.loads((EXAMPLES / "robots" / "paper-limited.toml").read_text())
    assert table["unit"] == "deg"  # the table's angles, the base's rpy among them
    table["base"] = {"xyz": list(t_xyz), "rpy": [math.degrees(a) for a in t_rpy]}
    return parse_config({"robot": table}, check_reach=False).robot  # the seed's default line is not this mount's


def test_run_file_base_answers_as_the_arm_at_the_origin(limited):
    at_origin = run_file_robot((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for what, xyz, rpy in axis_mapping_mounts(2, seed=23)[:5] + tilted_mounts(1, seed=24):
        t = transform(xyz, rpy)
        mounted = run_file_robot(xyz, rpy)
        queries = QUERIES if "tilt" not in what else {n: s for n, s in QUERIES.items() if not s.obstacles}
        for name, scene in queries.items():
            assert_same_answer(
                bezga.roadmap(at_origin, scene),
                bezga.roadmap(mounted, carried(scene, t)),
                t,
                f"run file {what}, {name}",
            )


def urdf_with_world_link(tmp_path, xyz, rpy) -> Path:
    """The KR 6 URDF under a world link joined to its base link at (xyz, rpy)."""
    text = (EXAMPLES / "robots" / "kuka-kr6-r700-sixx.urdf").read_text()
    joint = (
        f'  <link name="world"/>\n  <joint name="world_to_base" type="fixed">\n    <parent link="world"/>\n'
        f'    <child link="base_link"/>\n    <origin xyz="{xyz[0]!r} {xyz[1]!r} {xyz[2]!r}" rpy="{rpy[0]!r} {rpy[1]!r} {rpy[2]!r}"/>\n'
        f"  </joint>\n"
    )
    head, sep, rest = text.partition('<link name="base_link">')
    path = tmp_path / f"kr6-world-{abs(hash((xyz, rpy)))}.urdf"
    path.write_text(head + joint + sep + rest)
    return path


def test_urdf_world_link_answers_as_the_arm_at_the_origin(tmp_path):
    kr6 = bezga.Robot.from_urdf(EXAMPLES / "robots" / "kuka-kr6-r700-sixx.urdf")
    queries = {
        "tool down": bezga.Scenario(start=(0.35, 0.25, 0.3), goal=(0.4, -0.2, 0.45), rpy=(math.pi, 0.0, 0.0)),
        "tool down, box": bezga.Scenario(
            start=(0.35, 0.25, 0.3),
            goal=(0.4, -0.2, 0.45),
            rpy=(math.pi, 0.0, 0.0),
            obstacles=[bezga.Box((0.3, -0.05, 0.1), (0.5, 0.05, 0.3))],
        ),
    }
    answers = {name: bezga.roadmap(kr6, scene) for name, scene in queries.items()}
    assert answers["tool down"].solvable, answers["tool down"].reason  # a query worth comparing
    for what, xyz, rpy in [
        ("floor, offset", (1.0, 0.5, 0.0), (0.0, 0.0, 0.0)),
        ("pedestal", (0.0, 0.0, 0.8), (0.0, 0.0, math.pi / 2)),
        ("ceiling", (0.2, 0.1, 2.0), (math.pi, 0.0, 0.0)),
        ("wall", (-0.6, 0.0, 1.0), (0.0, math.pi / 2, 0.0)),
    ]:
        t = transform(xyz, rpy)
        mounted = bezga.Robot.from_urdf(urdf_with_world_link(tmp_path, xyz, rpy))
        np.testing.assert_allclose(
            mounted.fk(np.zeros(6)), t @ kr6.fk(np.zeros(6)), atol=1e-9
        )  # the world link is there
        for name, scene in queries.items():
            moved_scene = carried(scene, t)
            answer = bezga.roadmap(mounted, moved_scene)
            if what == "floor, offset":
                assert_same_answer(answers[name], answer, t, f"URDF {what}, {name}")
                continue
            # Frame 0 is derived from the URDF's root link: a turn about, or a shift along, the first
            # axis goes into the D-H table (theta1's offset, d1), so the lattice lies otherwise in the
            # arm's base frame (and a flipped first axis renames the branches). The verdict is the same;
            # the path, another one, must pass the analysis.
            at_origin = answers[name]
            assert (answer.code, answer.clear) == (at_origin.code, at_origin.clear), (
                f"URDF {what}, {name}: {answer.reason}\nat the origin: {at_origin.reason}"
            )
            if answer.solvable:
                report = bezga.analyse_path(
                    mounted, resampled(answer.path), rpy=moved_scene.rpy, obstacles=moved_scene.obstacles
                )
                assert report.executable and report.arm_clearance > 0, f"URDF {what}, {name}: {report.summary()}"


@pytest.mark.parametrize(
    "xyz, rpy",
    [((1.0, 0.5, 0.0), (0.0, 0.0, 0.0)), ((0.0, 0.0, 0.8), (0.0, 0.0, 0.0)), ((0.0, 0.0, 2.0), (math.pi, 0.0, 0.0))],
)
def test_executable_plan_of_a_mounted_arm_follows_the_straight_line_it_can_follow(limited, xyz, rpy):
    # The reported case: after with_base, a move the arm follows on a straight line was "infeasible".
    t = transform(xyz, rpy)
    scene = carried(bezga.Scenario(start=SEED_A, goal=SEED_B), t)
    mounted = limited.with_base(t)
    line = bezga.analyse_path(mounted, bezga.Planner(mounted, scene).straight_line().path, rpy=scene.rpy)
    assert line.executable
    result = bezga.Planner(mounted, scene, bezga.GAConfig(objective="executable", population=20, generations=10)).plan(
        order=3
    )
    assert result.status == "executable", result.reason
    assert bezga.analyse_path(mounted, result.path, rpy=scene.rpy).executable
