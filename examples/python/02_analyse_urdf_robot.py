"""Read a robot from its URDF and look at it: its limits, forward and inverse kinematics, the
configurations available along a straight line, and how close its links come to a box.

    python examples/python/02_analyse_urdf_robot.py
"""

from pathlib import Path

import numpy as np

import bezga

urdf = Path(__file__).resolve().parents[1] / "robots" / "kuka-kr6-r700-sixx.urdf"
robot = bezga.Robot.from_urdf(urdf)
print(f"robot {robot.name}")
for j, (lower, upper) in enumerate(zip(robot.lower, robot.upper), start=1):
    print(f"  joint {j}: {np.degrees(lower):7.1f} .. {np.degrees(upper):6.1f} deg")

# Forward kinematics, then every IK solution of that pose: the original angles are among them.
q = np.array([0.3, -0.8, 0.9, 0.2, 0.6, -0.4])
pose = robot.fk(q)
solutions = robot.ik_details(pose)
found = np.abs(solutions.q[solutions.valid] - q).max(axis=1).min()
print(
    f"tool at {np.round(pose[:3, 3], 4).tolist()} m; {int(solutions.valid.sum())} valid IK branches, "
    f"the original angles among them to {found:.1e} rad"
)

# The four configurations along a straight line, tool pointing down.
start, goal = (0.45, -0.2, 0.35), (0.45, 0.2, 0.35)
line = bezga.survey(robot, bezga.straight_line(start, goal, 200), rpy=(np.pi, 0.0, 0.0))
print(f"straight line {start} -> {goal}: {line.total} of {4 * len(line.points)} configurations available")

# Whole-arm clearance: the links (capsules from the URDF's collision shapes) against a box.
box = bezga.Box((0.3, -0.1, 0.0), (0.6, 0.1, 0.2))
print(f"clearance of the links to the box at q: {robot.arm_clearance(q, [box]):.3f} m")
