"""Mesh and point-cloud files in every format docs/cell.md and docs/robot-geometry.md name, not only
STL: a link's collision mesh as COLLADA (the IRB 2400 package's own DAE) or OBJ, found by a path
relative to the URDF's folder; an obstacle mesh from OBJ and PLY; a point cloud from a PCD file,
and a PCD row that is not finite named with the file and the row."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import bezga

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ROOT / "examples" / "robots" / "ros-industrial"
IRB2400 = PACKAGES / "abb_irb2400_support" / "urdf" / "irb2400.urdf"
MESHES = PACKAGES / "abb_irb2400_support" / "meshes" / "irb2400"
LINK_3 = "package://abb_irb2400_support/meshes/irb2400/collision/link_3.stl"
POSE = np.zeros(6)
NEAR_LINK_3 = bezga.Box((0.3, -0.5, 1.2), (0.5, 0.5, 1.4))  # above the upper arm at q = 0


def numbers(row) -> str:
    """A row of numbers as text that reads back to the same doubles."""
    return " ".join(repr(float(x)) for x in row)


def write_obj(path: Path, vertices: np.ndarray, triangles: np.ndarray) -> Path:
    lines = [f"v {numbers(v)}" for v in vertices] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in triangles]
    path.write_text("\n".join(lines) + "\n")
    return path


def write_ply(path: Path, vertices: np.ndarray, triangles: np.ndarray) -> Path:
    header = (
        f"ply\nformat ascii 1.0\nelement vertex {len(vertices)}\nproperty double x\nproperty double y\n"
        f"property double z\nelement face {len(triangles)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    body = [numbers(v) for v in vertices] + [f"3 {a} {b} {c}" for a, b, c in triangles]
    path.write_text(header + "\n".join(body) + "\n")
    return path


def corners(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """The triangles' corners as a sorted (3m, 3) array: the same for the same triangles in any vertex order."""
    points = np.asarray(vertices)[np.asarray(triangles)].reshape(-1, 3)
    return points[np.lexsort(points.T[::-1])]


@pytest.fixture(scope="module")
def stl_robot():
    return bezga.Robot.from_urdf(IRB2400, package_dirs=[PACKAGES])


def urdf_with_link_3(tmp_path: Path, filename: str) -> Path:
    """The IRB 2400's URDF in tmp_path with link 3's collision mesh at `filename`."""
    text = IRB2400.read_text()
    assert LINK_3 in text
    urdf = tmp_path / "irb2400.urdf"
    urdf.write_text(text.replace(LINK_3, filename))
    return urdf


def test_a_link_mesh_as_obj_at_a_path_relative_to_the_urdf_is_the_stl_one(stl_robot, tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    stl = bezga.Mesh(MESHES / "collision" / "link_3.stl")  # the file's own coordinates
    (tmp_path / "meshes").mkdir()
    write_obj(tmp_path / "meshes" / "link_3.obj", stl._core_shape.vertices, stl._core_shape.triangles)
    for filename in ("meshes/link_3.obj", "file://meshes/link_3.obj"):
        robot = bezga.Robot.from_urdf(urdf_with_link_3(tmp_path, filename), package_dirs=[PACKAGES])
        assert robot.warnings == []
        np.testing.assert_allclose(corners(*robot.link_meshes[2]), corners(*stl_robot.link_meshes[2]), atol=1e-12)
        assert robot.clearance(POSE, [NEAR_LINK_3]) == pytest.approx(stl_robot.clearance(POSE, [NEAR_LINK_3]), abs=1e-9)


def test_a_link_mesh_as_the_packages_collada_file_lies_where_its_stl_does(stl_robot, tmp_path, monkeypatch):
    # The package's visual DAE (Z up, metres) is the same link drawn finer: read as the collision
    # mesh it must lie in the same link frame, not turned to assimp's Y-up convention.
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    (tmp_path / "meshes").mkdir()
    shutil.copy(MESHES / "visual" / "link_3.dae", tmp_path / "meshes" / "link_3.dae")
    robot = bezga.Robot.from_urdf(urdf_with_link_3(tmp_path, "meshes/link_3.dae"), package_dirs=[PACKAGES])
    vertices, triangles = robot.link_meshes[2]
    stl_vertices, _ = stl_robot.link_meshes[2]
    assert len(triangles) > 0
    np.testing.assert_allclose(vertices.min(axis=0), stl_vertices.min(axis=0), atol=0.03)
    np.testing.assert_allclose(vertices.max(axis=0), stl_vertices.max(axis=0), atol=0.03)
    capsules = robot.fitted_capsules[2]
    assert len(capsules) >= 1  # fitted to the DAE's own triangles
    # The same file as an obstacle, in the file's own coordinates.
    dae = bezga.Mesh(MESHES / "visual" / "link_3.dae")._core_shape.vertices
    stl = bezga.Mesh(MESHES / "collision" / "link_3.stl")._core_shape.vertices
    np.testing.assert_allclose(dae.min(axis=0), stl.min(axis=0), atol=0.03)
    np.testing.assert_allclose(dae.max(axis=0), stl.max(axis=0), atol=0.03)


def test_an_obstacle_mesh_from_obj_and_ply_is_the_stl_one(tmp_path):
    stl = bezga.Mesh(MESHES / "collision" / "link_4.stl")
    vertices, triangles = stl._core_shape.vertices, stl._core_shape.triangles
    pose = np.eye(4)
    pose[:3, 3] = (0.9, 0.0, 0.6)
    obj = bezga.Mesh(write_obj(tmp_path / "part.obj", vertices, triangles), pose=pose)
    ply = bezga.Mesh(write_ply(tmp_path / "part.ply", vertices, triangles), pose=pose)
    placed = bezga.Mesh(MESHES / "collision" / "link_4.stl", pose=pose)
    expected = corners(placed._core_shape.vertices, placed._core_shape.triangles)
    for mesh in (obj, ply):
        got = corners(mesh._core_shape.vertices, mesh._core_shape.triangles)
        np.testing.assert_allclose(got, expected, atol=1e-12)
    robot = bezga.Robot.preset("paper")
    q = np.zeros(6)
    assert np.isfinite(robot.clearance(q, [placed]))
    assert robot.clearance(q, [obj]) == pytest.approx(robot.clearance(q, [placed]), abs=1e-9)
    assert robot.clearance(q, [ply]) == pytest.approx(robot.clearance(q, [placed]), abs=1e-9)


def test_a_point_cloud_from_a_pcd_file_and_a_row_that_is_not_finite(tmp_path):
    header = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
    good = tmp_path / "scan.pcd"
    good.write_text(header + "POINTS 3\nDATA ascii\n0.5 0 0.4\n0.5 0.25 0.4\n-1 2 3\n")
    cloud = bezga.PointCloud(good, 0.01)
    np.testing.assert_array_equal(cloud.points, [[0.5, 0, 0.4], [0.5, 0.25, 0.4], [-1, 2, 3]])
    bad = tmp_path / "holes.pcd"
    bad.write_text(header + "POINTS 3\nDATA ascii\n0.5 0 0.4\n0.5 nan 0.4\n-1 2 3\n")
    with pytest.raises(ValueError, match=r"holes\.pcd.*row 1 \(0\.5, nan, 0\.4\) is not finite"):
        bezga.PointCloud(bad, 0.01)
