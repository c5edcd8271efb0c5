"""The benchmark's queries: loading the committed file, and the end configurations every method shares."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import bezga

QUERY_FILE = Path(__file__).with_name("queries-paper-limited.json")


@dataclass(frozen=True)
class Query:
    index: int
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    boxes: tuple[bezga.Box, ...]
    seed: int  # for the planners: the GA's seed and OMPL's RNG seed
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the fixed tool orientation of this query


def load(path=QUERY_FILE) -> tuple[dict, list[Query]]:
    """The file's header (preset, rpy, safe_distance, rules) and its queries.

    A query's orientation is its own "rpy" when it has one (the second set mixes orientations;
    its header's rpy is null), else the header's."""
    data = json.loads(Path(path).read_text())
    queries = [
        Query(
            q["index"],
            tuple(q["start"]),
            tuple(q["goal"]),
            tuple(bezga.Box(b["min"], b["max"]) for b in q["boxes"]),
            q["seed"],
            tuple(q.get("rpy", data["rpy"])),
        )
        for q in data["queries"]
    ]
    header = {key: value for key, value in data.items() if key != "queries"}
    return header, queries


def arm_clearance(robot, q, boxes):
    """Whole-arm clearance (m) of q (6,) or (N, 6): the link capsules against the boxes; +inf without boxes."""
    return robot.arm_clearance(q, boxes)


def pose(point, rpy) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = bezga.rotation_from_rpy(rpy)
    T[:3, 3] = point
    return T


def end_configurations(robot, start, goal, rpy) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(8, 6) start and goal configurations per IK branch (the goal's nearest the start's
    within limits) and (8,) whether the branch is valid at both ends."""
    q_start, valid_start = robot.ik(pose(start, rpy))
    q_goal = np.full((8, 6), np.nan)
    valid_goal = np.zeros(8, bool)
    for b in np.flatnonzero(valid_start):
        q, valid = robot.ik(pose(goal, rpy), reference=q_start[b])
        q_goal[b], valid_goal[b] = q[b], valid[b]
    return q_start, q_goal, valid_start & valid_goal


def shared_branch(robot, query: Query, rpy) -> tuple[int, np.ndarray, np.ndarray, float]:
    """The branch valid at both ends whose arm is farthest from the boxes at its worse end
    (ties: the lowest index); its start and goal configurations and that clearance.
    Branch -1 (and NaN configurations) when no branch is valid at both ends."""
    q_start, q_goal, both = end_configurations(robot, query.start, query.goal, rpy)
    best, best_clearance = -1, -np.inf
    for b in np.flatnonzero(both):
        clearance = min(arm_clearance(robot, q_start[b], query.boxes), arm_clearance(robot, q_goal[b], query.boxes))
        if clearance > best_clearance:
            best, best_clearance = int(b), float(clearance)
    if best < 0:
        return -1, np.full(6, np.nan), np.full(6, np.nan), -np.inf
    return best, q_start[best], q_goal[best], best_clearance


def query_scene(query: Query, header: dict, points: int, **keywords) -> bezga.Scenario:
    """The query's scenario: its ends, orientation and boxes, the set's safe distance, `points`
    samples; `keywords` (e.g. the orientation freedom) passed on to bezga.Scenario."""
    return bezga.Scenario(
        query.start,
        query.goal,
        rpy=query.rpy,
        points=points,
        obstacles=query.boxes,
        safe_distance=header["safe_distance"],
        **keywords,
    )


def executable_ga(args, seed: int) -> bezga.GAConfig:
    """The benchmarks' planner settings: the executable objective, one thread, the command line's
    population, generations and bounds, the query's seed."""
    return bezga.GAConfig(
        objective="executable",
        population=args.population,
        generations=args.generations,
        bounds=args.bounds,
        seed=seed,
        threads=1,
    )


def timed_plan(robot, scene, ga: bezga.GAConfig, order: int):
    """(result, seconds) of one Planner(robot, scene, ga).plan(order), wall clock."""
    began = time.perf_counter()
    result = bezga.Planner(robot, scene, ga).plan(order=order)
    return result, time.perf_counter() - began
