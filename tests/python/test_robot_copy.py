"""A copy is the same robot and the same scene: pickling, to_dict / from_dict and == keep the arm's
own geometry (link meshes, tool mesh, allowed self-collision pairs, URDF link names) and the cell's
shapes, and a batch's worker processes (which get the robot by pickling) give a direct plan's answers."""

from __future__ import annotations

import json
import pickle
import textwrap

import numpy as np
import pytest
from irb2400_meshes import PACKAGES, SRDF, URDF

import bezga
from bezga import batch
from bezga.io.config import load_config

TOOL_POSE = np.eye(4)
TOOL_POSE[2, 3] = 0.12  # a 12 cm spindle: its box sits beyond the flange
TOOL_GEOMETRY = {
    "box": (0.04, 0.04, 0.12),
    "pose": np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.06], [0, 0, 0, 1]]),
}
DOWN = (0.0, np.pi, 0.0)  # the tool pointing down
OBSTACLES = [bezga.Box((0.6, -0.3, 0.0), (1.0, 0.3, 0.6)), bezga.Sphere((0.2, 0.6, 0.9), 0.15)]


@pytest.fixture(scope="module")
def irb2400():
    """The IRB 2400 from its URDF (meshes through package://), the SRDF's allowed pairs, a tool mesh."""
    return bezga.Robot.from_urdf(URDF, package_dirs=[PACKAGES], srdf=SRDF).with_tool(TOOL_POSE, TOOL_GEOMETRY)


@pytest.fixture(scope="module")
def configurations(irb2400):
    return np.random.default_rng(7).uniform(irb2400.lower, irb2400.upper, (300, 6))


def copies(robot):
    yield "pickle", pickle.loads(pickle.dumps(robot))
    yield "to_dict", bezga.Robot.from_dict(robot.to_dict())
    yield "to_dict through JSON", bezga.Robot.from_dict(json.loads(json.dumps(robot.to_dict())))


def test_the_meshed_robot_is_what_the_test_needs(irb2400, configurations):
    assert all(mesh is not None for mesh in irb2400.link_meshes) and irb2400.tool_mesh is not None
    assert irb2400.allowed_collisions.any()
    touching = irb2400.self_collision(configurations)
    assert 0 < touching.sum() < len(touching)  # both answers occur, so comparing them means something


def test_every_copy_has_the_same_geometry_and_answers(irb2400, configurations):
    clearance = irb2400.clearance(configurations, OBSTACLES)
    touching = irb2400.self_collision(configurations)
    for how, copy in copies(irb2400):
        assert copy == irb2400 and hash(copy) == hash(irb2400), how
        for mine, theirs in zip(copy.link_meshes, irb2400.link_meshes):
            assert all(np.array_equal(a, b) for a, b in zip(mine, theirs)), how
        assert all(np.array_equal(a, b) for a, b in zip(copy.tool_mesh, irb2400.tool_mesh)), how
        assert np.array_equal(copy.allowed_collisions, irb2400.allowed_collisions), how
        assert copy.checked_pairs == irb2400.checked_pairs, how
        for mine, theirs in zip(copy.fitted_capsules, irb2400.fitted_capsules):
            assert len(mine) == len(theirs) and all(
                np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[2] == b[2] for a, b in zip(mine, theirs)
            ), how
        assert np.array_equal(copy.clearance(configurations, OBSTACLES), clearance), how  # bit for bit
        assert np.array_equal(copy.self_collision(configurations), touching), how


def test_a_copy_keeps_the_link_names_an_srdf_is_read_by(irb2400):
    copy = pickle.loads(pickle.dumps(irb2400))
    again = copy.with_allowed_collisions(np.zeros((7, 7), dtype=bool)).with_srdf(SRDF)
    assert np.array_equal(again.allowed_collisions, irb2400.allowed_collisions)


def test_equality_sees_the_meshes_the_tool_and_the_allowed_pairs(irb2400):
    links = [tuple(np.array(a) for a in mesh) for mesh in irb2400.link_meshes]
    moved = [links[0]] + [(links[1][0] + [0.0, 0.0, 1e-9], links[1][1])] + links[2:]
    different = {
        "a vertex moved by 1 nm": irb2400.with_mesh_arrays(moved, irb2400.tool_mesh),
        "no tool mesh": irb2400.with_mesh_arrays(links, None),
        "no link meshes": irb2400.with_mesh_arrays([None] * 6, irb2400.tool_mesh),
        "no allowed pairs": irb2400.with_allowed_collisions(np.zeros((7, 7), dtype=bool)),
    }
    assert irb2400.with_mesh_arrays(links, irb2400.tool_mesh) == irb2400  # the same arrays again
    for what, robot in different.items():
        assert robot != irb2400, what
        assert pickle.loads(pickle.dumps(robot)) == robot, what


def test_bad_geometry_tables_name_the_key(irb2400):
    table = irb2400.to_dict()
    for key, value, needle in (
        ("link_meshes", [{}] * 5, "robot.link_meshes: must be six tables"),
        ("tool_mesh", {"vertices": []}, "robot.tool_mesh: must be a table with vertices and triangles"),
        ("allowed_collisions", [[0, 7]], "robot.allowed_collisions: must be pairs of part indices 0..6"),
        ("link_names", {"base": []}, "robot.link_names: must be a table with base"),
    ):
        with pytest.raises(ValueError, match=needle):
            bezga.Robot.from_dict({**table, key: value})
    bad = [dict(m) for m in table["link_meshes"]]
    bad[2] = {"vertices": [[0.0, float("nan"), 0.0]] * 3, "triangles": [[0, 1, 2]]}
    with pytest.raises(ValueError, match=r"link_meshes\[2\]"):
        bezga.Robot.from_dict({**table, "link_meshes": bad})


def test_a_run_file_names_the_urdf_its_packages_and_its_srdf(tmp_path):
    path = tmp_path / "run.toml"
    path.write_text(
        textwrap.dedent(f"""
        [robot]
        urdf = "{URDF}"
        package_dirs = ["{PACKAGES}"]
        srdf = "{SRDF}"
        """),
        encoding="utf-8",
    )
    robot = load_config(path, check_reach=False).robot
    assert robot == bezga.Robot.from_urdf(URDF, package_dirs=[PACKAGES], srdf=SRDF)
    with pytest.raises(ValueError, match=r"robot\.srdf: only with robot\.urdf"):
        bezga.Robot.from_dict({**bezga.Robot.preset("paper-limited").to_dict(), "srdf": "x.srdf"})


def test_a_batch_in_worker_processes_gives_the_direct_plans_answers(tmp_path, irb2400):
    settings = tmp_path / "settings.toml"
    settings.write_text(
        'orders = [3]\n[robot]\npreset = "paper-limited"\n[scenario]\npoints = 40\n'
        "[ga]\npopulation = 10\ngenerations = 4\n",
        encoding="utf-8",
    )
    config = load_config(settings, check_reach=False)
    scenario = bezga.Scenario(points=40, rpy=DOWN, obstacles=OBSTACLES)
    config = type(config)(robot=irb2400, scenario=scenario, ga=config.ga, orders=(3,))
    ends = [((0.9, 0.5, 1.1), (0.9, -0.5, 1.1)), ((0.8, 0.4, 0.8), (0.8, -0.4, 0.8))]
    queries = tmp_path / "queries.csv"
    queries.write_text(
        "id,start_x,start_y,start_z,goal_x,goal_y,goal_z,seed\n"
        + "".join(f"q{i},{a[0]},{a[1]},{a[2]},{b[0]},{b[1]},{b[2]},{i}\n" for i, (a, b) in enumerate(ends)),
        encoding="utf-8",
    )
    batch.run_batch(queries, config, tmp_path / "out", engine="pool", workers=2)
    import pyarrow.parquet as pq

    rows = {r["id"]: r for r in pq.read_table(tmp_path / "out" / batch.RESULTS).to_pylist()}
    capsule_arm = irb2400.with_mesh_arrays([None] * 6, None)
    for i, (a, b) in enumerate(ends):
        row = rows[f"q{i}"]
        assert row["error"] is None, row["error"]
        query = bezga.Scenario(start=a, goal=b, points=40, rpy=DOWN, obstacles=OBSTACLES)
        direct = bezga.Planner(irb2400, query, bezga.GAConfig(population=10, generations=4, seed=i, threads=1)).plan(3)
        assert (row["status"], row["reason"]) == (direct.status, direct.reason)
        assert np.array_equal(np.array(row["control_points"]), direct.control_points)
        report = bezga.analyse_path(
            irb2400, direct.path, rpy=DOWN, obstacles=query.obstacles, safe_distance=query.safe_distance
        )
        assert row["arm_clearance"] == report.arm_clearance
        without = bezga.analyse_path(capsule_arm, direct.path, rpy=DOWN, obstacles=query.obstacles)
        assert without.arm_clearance != report.arm_clearance  # the meshes change the answer a worker must give


def test_a_scene_of_shapes_survives_pickling_and_compares_by_value():
    rng = np.random.default_rng(3)
    vertices = rng.uniform(-0.1, 0.1, (4, 3)) + [0.5, 0.0, 0.4]
    tetrahedron = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    mesh = bezga.Mesh.from_triangles(vertices, tetrahedron, "fixture")
    cloud = bezga.PointCloud(rng.uniform(-0.2, 0.2, (200, 3)) + [0.0, 0.5, 0.3], 0.01)
    cylinder = bezga.Cylinder(0.05, 0.8, center=(-0.3, 0.0, 0.4))
    scene = bezga.Scenario(obstacles=[OBSTACLES[0], bezga.Sphere((0.2, 0.3, 0.8), 0.05), cylinder, mesh, cloud])
    copy = pickle.loads(pickle.dumps(scene))
    assert copy == scene and hash(copy) == hash(scene)
    robot = bezga.Robot.preset("paper-limited")
    q = np.random.default_rng(4).uniform(robot.lower, robot.upper, (50, 6))
    assert np.array_equal(robot.clearance(q, copy.obstacles), robot.clearance(q, scene.obstacles))
    assert bezga.PointCloud(np.array(cloud.points), 0.01) == cloud
    assert bezga.PointCloud(np.array(cloud.points), 0.02) != cloud
    assert bezga.Mesh.from_triangles(vertices + 1e-9, tetrahedron, "fixture") != mesh  # same name, other triangles
    assert bezga.Mesh.from_triangles(vertices, tetrahedron, "fixture") == mesh
