"""The cell's field resolves far enough for a real arm's thick links: the IRB 2400's fitted base-link
capsule (radius 0.37 m) clear of a table by 0.33 m is shown clear of the safe distance by the
field's bound, not only by the exact distance (docs/cell.md)."""

from pathlib import Path

import numpy as np
import pytest

import bezga
from bezga.obstacles import THICK_LINK_RADIUS, cell_cap, core_cell

PACKAGES = Path(__file__).resolve().parents[2] / "examples" / "robots" / "ros-industrial"
URDF = PACKAGES / "abb_irb2400_support" / "urdf" / "irb2400.urdf"
SAFE = 0.05


def box_mesh(lo, hi, name: str) -> bezga.Mesh:
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    faces = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1]]
    faces += [[2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    return bezga.Mesh.from_triangles(corners, np.array(faces), name)


def test_cap_covers_safe_distance_thick_link_and_slack():
    cell = core_cell((bezga.Sphere((0.0, 0.0, 0.0), 0.1),), SAFE)
    assert cell.cap == cell_cap(SAFE) >= SAFE + THICK_LINK_RADIUS + cell.bound_slack


def test_thick_base_link_shown_clear_by_the_field():
    robot = bezga.Robot.from_urdf(URDF, package_dirs=[PACKAGES])
    assert robot.fitted_capsules[0][0][2] > 0.35  # the base link's capsule is thick
    lo, hi = (0.7, -0.6, 0.0), (1.3, 0.6, 0.35)
    cell = core_cell((box_mesh(lo, hi, "table"),), SAFE)
    q = np.zeros((1, 6))
    exact = cell.arm_clearance(robot._core, q)[0]
    bound = cell.arm_clearance_bound(robot._core, q)[0]
    assert exact == pytest.approx(robot.arm_clearance(q, [bezga.Box(lo, hi)])[0], abs=1e-6)  # the box's surface
    assert exact > 0.3
    assert SAFE <= bound <= exact  # conservative, and tight enough to show the safe distance
