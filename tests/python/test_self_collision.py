"""robot.clearance and robot.self_collision (cpp/include/bezga/collision/mesh_distance.hpp), the
allowed pairs from an SRDF or by sampling, and self-collision in the status, on the IRB 2400 with
its own collision meshes (tests/python/irb2400_meshes.py)."""

from __future__ import annotations

import mesh_shapes
import numpy as np
import pytest
from irb2400_meshes import PACKAGES, SRDF, URDF, irb2400

import bezga
from bezga import _core

BOX = bezga.Box((0.9, -0.3, 0.0), (1.3, 0.3, 0.4))
FOLDED = np.array(
    [0.0, 0.0, 1.4, 0.0, 0.0, 0.0]
)  # joint 3 beyond its limit 1.1345: the forearm folded onto the upper arm


@pytest.fixture(scope="module")
def meshed():
    return irb2400()


@pytest.fixture(scope="module")
def meshed_srdf():
    return irb2400(srdf=True)


def test_clearance_takes_one_or_many_configurations(meshed):
    q = np.array([[0.1, 0.2, -0.3, 0.0, 0.5, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    many = meshed.clearance(q, [BOX])
    assert many.shape == (2,)
    assert meshed.clearance(q[1], [BOX]) == many[1]
    assert np.all(np.isinf(meshed.clearance(q, [])))


def test_self_collision_takes_one_or_many_configurations_and_gives_bools(meshed):
    allowed = np.zeros((7, 7), dtype=bool)
    allowed[3, 5] = allowed[5, 3] = True  # link 4 and link 6 touch at q = 0 (the SRDF allows them)
    robot = meshed.with_allowed_collisions(allowed)
    q = np.array([FOLDED, np.zeros(6), [0.3, -0.2, 0.4, 0.5, -0.9, 1.0]])
    many = robot.self_collision(q)
    assert many.shape == (3,) and many.dtype == bool
    assert many.tolist() == [True, False, False]
    assert robot.self_collision(FOLDED) is True and robot.self_collision(q[1]) is False
    assert robot.self_contact(FOLDED) == ("link 2", "link 4")


def test_without_meshes_clearance_is_the_capsules_and_the_tool_point():
    robot = bezga.Robot.preset("paper-limited")
    box = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))
    q = np.array([[0.3, -0.4, 0.5, 0.1, 0.7, 0.0], [1.0, -0.2, 0.1, 0.0, -0.5, 0.3]])
    tool = robot.fk(q)[:, :3, 3]
    tool_distance = np.linalg.norm(
        np.maximum(np.maximum(np.asarray(box.min) - tool, 0), tool - np.asarray(box.max)), axis=1
    )
    expected = np.minimum(robot.arm_clearance(q, [box]), tool_distance)
    # FCL (robot.clearance) against the closed form (arm_clearance): GJK converges to about 1e-8 m.
    np.testing.assert_allclose(robot.clearance(q, [box]), expected, rtol=0, atol=1e-7)
    assert not robot.self_collision(q).any()
    assert robot.checked_pairs == []


def test_the_meshes_are_closer_than_nothing_and_a_box_through_a_link_touches(meshed):
    q = np.zeros(6)
    wrist = meshed.frames(q)[4][:3, 3]
    through = bezga.Box(tuple(wrist - 0.05), tuple(wrist + 0.05))
    assert meshed.clearance(q, [through]) == 0.0
    assert meshed.clearance(q, [BOX]) > 0


def test_the_folded_wrist_self_collides_and_the_srdf_leaves_its_pairs_out(meshed, meshed_srdf):
    assert meshed.self_collision(FOLDED)
    contact = meshed.self_contact(FOLDED)
    assert contact == ("link 2", "link 4")
    # Every pair in contact at FOLDED is one the SRDF disables: with it, none counts.
    assert not meshed_srdf.self_collision(FOLDED)
    assert meshed_srdf.self_contact(FOLDED) is None


def test_the_srdf_pairs_map_to_links_and_are_not_checked(meshed, meshed_srdf):
    allowed = meshed_srdf.allowed_collisions
    assert allowed.shape == (7, 7) and (allowed == allowed.T).all()
    # abb_irb2400.srdf disables link_1-link_3, link_2-link_4..6, link_3-link_5..6 and link_4-link_6,
    # and the adjacent pairs; the base's pairs are left out (no base mesh).
    for a, b in [(0, 2), (1, 3), (1, 4), (1, 5), (2, 4), (2, 5), (3, 5), (0, 1), (4, 5)]:
        assert allowed[a, b], (a, b)
    for a, b in [(0, 3), (0, 4), (0, 5)]:
        assert not allowed[a, b], (a, b)
    assert set(meshed_srdf.checked_pairs) == {(0, 3), (0, 4), (0, 5)}
    assert (1, 3) in meshed.checked_pairs and (3, 5) in meshed.checked_pairs


def test_without_an_srdf_a_meshed_arm_gets_the_sampled_pairs():
    """from_urdf's default for an arm with meshes: the pairs sampling finds (adjacent, never or
    always in contact), which leave out link 4-link 6 as the SRDF does, so the arm at rest is free."""
    plain = bezga.Robot.from_urdf(URDF, package_dirs=[PACKAGES])
    sampled = plain.with_allowed_collisions(np.zeros((7, 7), dtype=bool)).with_sampled_allowed_collisions()
    assert (plain.allowed_collisions == sampled.allowed_collisions).all()
    assert plain.allowed_collisions[3, 5]
    assert not plain.self_collision(np.zeros(6))


def test_link_4_and_link_6_touch_at_zero_as_the_srdf_says(meshed, meshed_srdf):
    # The SRDF gives link_4-link_6 the reason "Default": in contact in the zero configuration.
    assert meshed.self_contact(np.zeros(6)) == ("link 4", "link 6")
    assert not meshed_srdf.self_collision(np.zeros(6))


def test_sampled_allowed_pairs_are_seeded_and_hold_the_adjacent_ones(meshed):
    first = meshed.with_sampled_allowed_collisions(samples=200, seed=5).allowed_collisions
    again = meshed.with_sampled_allowed_collisions(samples=200, seed=5).allowed_collisions
    np.testing.assert_array_equal(first, again)
    for j in range(5):
        assert first[j, j + 1]
    # link_4-link_6 touch in every configuration (the SRDF's "Default"): allowed.
    assert first[3, 5]
    assert (first == first.T).all()


def test_self_collision_in_the_status_names_the_links_and_the_point(meshed, meshed_srdf):
    scenario = bezga.Scenario(
        start=(0.9, 0.2, 1.1), goal=(0.9, -0.2, 1.1), rpy=(0.0, 1.5707963267948966, 0.0), points=50
    )
    result = bezga.Planner(meshed, scenario, bezga.GAConfig()).straight_line()
    assert result.status == "not-found"
    assert "collides with" in result.reason and "self-collision" in result.reason
    assert result.self_collision_index >= 0
    names = {f"link {result.self_collision_first + 1}", f"link {result.self_collision_second + 1}"}
    assert all(name in result.reason for name in names)
    allowed = bezga.Planner(meshed_srdf, scenario, bezga.GAConfig()).straight_line()
    assert allowed.self_collision_index == -1
    assert "self-collision" not in allowed.reason


def test_the_result_says_the_exact_clearance_and_the_capsules_beside_it(meshed_srdf):
    scenario = bezga.Scenario(
        start=(0.9, 0.2, 1.1), goal=(0.9, -0.2, 1.1), rpy=(0.0, 1.5707963267948966, 0.0), points=50, obstacles=[BOX]
    )
    result = bezga.Planner(meshed_srdf, scenario, bezga.GAConfig()).straight_line()
    q = result.analyse(meshed_srdf).joint_angles
    links_exact = _core.robot_part_clearances(meshed_srdf._core, q, [_core.Box(BOX.min, BOX.max)])[:, :6].min()
    assert result.clearance == pytest.approx(min(links_exact, result.tool_clearance), abs=1e-12)
    assert result.capsule_clearance != result.clearance


def test_bad_input_names_the_field(tmp_path):
    robot = bezga.Robot.from_urdf(URDF, package_dirs=[PACKAGES])
    with pytest.raises(FileNotFoundError, match="no such SRDF"):
        bezga.Robot.from_urdf(URDF, package_dirs=[PACKAGES], srdf=tmp_path / "missing.srdf")
    other = tmp_path / "other.srdf"
    other.write_text('<robot name="x"><disable_collisions link1="link_1" link2="link_7" reason="Never"/></robot>')
    with pytest.raises(ValueError, match="line 1: link2 'link_7' is no link of the robot"):
        robot.with_srdf(other)
    broken = tmp_path / "broken.srdf"
    broken.write_text("<robot><disable_collisions link1=")
    with pytest.raises(ValueError, match="not readable XML"):
        robot.with_srdf(broken)
    with pytest.raises(ValueError, match="no URDF link names"):
        bezga.Robot.preset("paper").with_srdf(SRDF)
    with pytest.raises(ValueError, match=r"allowed_collisions\[0\]"):
        robot.with_allowed_collisions([(0, 9)])
    with pytest.raises(ValueError, match="samples"):
        robot.with_sampled_allowed_collisions(samples=0)
    with pytest.raises(ValueError, match="q"):
        robot.clearance(np.zeros((2, 5)), [BOX])
    nan_mesh = (np.array([[0.0, 0, 0], [np.nan, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match=r"robot.link_meshes\[2\]"):
        robot.with_mesh_arrays([None, None, nan_mesh, None, None, None])


# --- the meshes against spheres, point clouds and meshes: exact, not the capsules -----------------
REACH = np.array([0.3, 0.2, -0.1, 0.4, 0.6, 0.2])


def _world_triangles(robot, q) -> np.ndarray:
    """Every link's mesh triangles at q, world coordinates: (m, 3, 3)."""
    frames = robot.frames(q)
    out = []
    for j, (vertices, triangles) in enumerate(robot.link_meshes):
        world = vertices @ frames[j + 1][:3, :3].T + frames[j + 1][:3, 3]
        out.append(world[triangles])
    return np.concatenate(out)


def _point_triangle_distances(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """(k,) the smallest distance from each point to the triangles (m, 3, 3): the plane where the
    projection falls inside, else the nearest edge."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    normal = np.cross(b - a, c - a)
    area = np.linalg.norm(normal, axis=1)
    unit = normal / np.where(area > 0, area, 1.0)[:, None]
    out = np.full(len(points), np.inf)
    for k, p in enumerate(points):
        height = np.einsum("ij,ij->i", p - a, unit)
        foot = p - height[:, None] * unit
        inside = area > 0
        for u, v in ((a, b), (b, c), (c, a)):
            inside &= np.einsum("ij,ij->i", np.cross(v - u, foot - u), normal) >= 0
        best = np.where(inside, np.abs(height), np.inf)
        for u, v in ((a, b), (b, c), (c, a)):
            edge = v - u
            t = np.clip(
                np.einsum("ij,ij->i", p - u, edge) / np.maximum(np.einsum("ij,ij->i", edge, edge), 1e-300), 0, 1
            )
            best = np.minimum(best, np.linalg.norm(u + t[:, None] * edge - p, axis=1))
        out[k] = best.min()
    return out


def _beyond(robot, q, link: int, direction, gap: float) -> np.ndarray:
    """A point `gap` beyond the link's mesh at q along the unit direction."""
    vertices, _ = robot.link_meshes[link]
    frame = robot.frames(q)[link + 1]
    world = vertices @ frame[:3, :3].T + frame[:3, 3]
    direction = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    return world[np.argmax(world @ direction)] + gap * direction


def test_clearance_to_a_sphere_and_a_point_cloud_is_the_mesh_distance(meshed):
    triangles = _world_triangles(meshed, REACH)
    centre = _beyond(meshed, REACH, 3, (0.0, 1.0, 0.3), 0.07)
    sphere = bezga.Sphere(tuple(centre), 0.03)
    expected = _point_triangle_distances(centre[None], triangles)[0] - 0.03
    assert expected > 0.01
    assert meshed.clearance(REACH, [sphere]) == pytest.approx(expected, abs=1e-6)
    assert abs(meshed.clearance(REACH, [sphere]) - meshed.arm_clearance(REACH, [sphere])) > 1e-3

    rng = np.random.default_rng(5)
    points = _beyond(meshed, REACH, 1, (-1.0, 0.0, 0.0), 0.15) + rng.normal(0.0, 0.02, (200, 3))
    cloud = bezga.PointCloud(points, 0.01)
    expected = _point_triangle_distances(points, triangles).min() - 0.01
    assert expected > 0.005
    assert meshed.clearance(REACH, [cloud]) == pytest.approx(expected, abs=1e-6)
    assert abs(meshed.clearance(REACH, [cloud]) - meshed.arm_clearance(REACH, [cloud])) > 1e-3
    # Both together, and with a box: the smallest of them.
    many = meshed.clearance(np.stack([REACH, REACH]), [BOX, sphere, cloud])
    assert (
        many[0]
        == many[1]
        == min(meshed.clearance(REACH, [BOX]), meshed.clearance(REACH, [sphere]), meshed.clearance(REACH, [cloud]))
    )


def test_clearance_to_a_mesh_is_between_the_capsules_and_the_nearest_vertex(meshed):
    """A torus above the forearm: the mesh distance is at least the capsules' (they hold the mesh)
    and at most the nearest vertex-to-triangle distance either way (a distance between two points
    of the meshes); the C++ tests check it against FCL's mesh-to-mesh distance to 1e-6."""
    vertices, triangles = mesh_shapes.torus(_beyond(meshed, REACH, 2, (0, 0, 1), 0.06), 0.08, 0.02, 24, 12)
    torus = bezga.Mesh.from_triangles(vertices, triangles, "torus")
    arm = _world_triangles(meshed, REACH)
    arm_vertices = arm.reshape(-1, 3)
    upper = min(
        _point_triangle_distances(vertices, arm).min(),
        _point_triangle_distances(arm_vertices, vertices[triangles]).min(),
    )
    got = meshed.clearance(REACH, [torus])
    capsules = meshed.arm_clearance(REACH, [torus])
    assert 0.01 < got <= upper + 1e-9
    assert got > capsules + 1e-3
