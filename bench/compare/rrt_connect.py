"""OMPL's RRT-Connect in joint space, set up as a user would: bounds = joint limits, a state is valid
within the limits and with whole-arm clearance > 0 from every box; solve, then simplify.

OMPL is a benchmark dependency only (`pip install ompl`, 2.x wheels); the library never imports it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from queries import arm_clearance

ou.setLogLevel(ou.LogLevel.LOG_NONE)  # re-seeding per query makes OMPL log an error; the seeding still holds
VALIDITY_RESOLUTION = 0.002  # of the space's extent (~13 rad here): edges checked every ~0.026 rad


@dataclass
class JointPath:
    solved: bool  # an exact solution within the time limit
    vertices: np.ndarray  # (k, 6) the simplified path's states; empty when not solved
    plan_time_s: float  # solve + simplify, wall (perf_counter)
    checks: int  # state validity checks


def plan(robot, boxes, q_start, q_goal, *, seed: int, time_limit_s: float) -> JointPath:
    ou.RNG.setSeed(seed)  # before any sampler of this query exists: the same query, the same tree
    space = ob.RealVectorStateSpace(6)
    bounds = ob.RealVectorBounds(6)
    for j, (lo, hi) in enumerate(zip(robot.lower, robot.upper)):
        bounds.setLow(j, lo)
        bounds.setHigh(j, hi)
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    checks = 0
    box_list = list(boxes)

    def valid(state) -> bool:
        nonlocal checks
        checks += 1
        q = [state[j] for j in range(6)]
        return space.satisfiesBounds(state) and arm_clearance(robot, q, box_list) > 0.0

    setup.setStateValidityChecker(valid)
    setup.getSpaceInformation().setStateValidityCheckingResolution(VALIDITY_RESOLUTION)
    start, goal = space.allocState(), space.allocState()
    for j in range(6):
        start[j], goal[j] = float(q_start[j]), float(q_goal[j])
    setup.setStartAndGoalStates(start, goal)
    setup.setPlanner(og.RRTConnect(setup.getSpaceInformation()))
    began = time.perf_counter()
    status = setup.solve(time_limit_s)
    solved = bool(status) and setup.haveExactSolutionPath()
    if solved:
        setup.simplifySolution()
    elapsed = time.perf_counter() - began
    if not solved:
        return JointPath(False, np.empty((0, 6)), elapsed, checks)
    path = setup.getSolutionPath()
    vertices = np.array([[path.getState(i)[j] for j in range(6)] for i in range(path.getStateCount())])
    return JointPath(True, vertices, elapsed, checks)


def densify(vertices: np.ndarray, count: int) -> np.ndarray:
    """``count`` states equally spaced by joint-space (Euclidean) arc length along the polyline, as OMPL interpolates."""
    s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(vertices, axis=0), axis=1))))
    t = np.linspace(0.0, s[-1], count)
    return np.column_stack([np.interp(t, s, vertices[:, j]) for j in range(6)])
