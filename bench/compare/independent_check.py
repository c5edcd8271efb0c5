#!/usr/bin/env python3
"""An independent resolution-complete check of the roadmap's verdicts.

    taskset -c 0 env OMP_NUM_THREADS=1 /work/main/.venv/bin/python bench/compare/independent_check.py
    taskset -c 0 env OMP_NUM_THREADS=1 /work/main/.venv/bin/python bench/compare/independent_check.py \\
        --file bench/compare/queries-paper-limited-down.json --resolution 0.02
    ... independent_check.py --file bench/compare/queries-paper-limited-down.json --replay 28 53   # saved paths

A second implementation of "is there an executable, collision-free path at resolution h", in
NumPy/SciPy over bezga's public batch kernels only (robot.ik, robot.arm_clearance, robot.frames,
bezga.analyse_path); it never calls bezga.roadmap or its C++ code. Per query (at its fixed
orientation):

- Grid: tool positions on the world lattice h * (i, j, k) whose wrist centre lies in the ball
  that bounds it (|a1| + the D-H lengths of links 2-4 around the shoulder height). At each, the
  eight IK branches from robot.ik; every angle is taken as its alternative within the limits
  (joints whose limits span more than a full turn are compared modulo 2 pi instead).
- Nodes: (grid point, branch) where the branch is valid. An arm configuration is a branch and its
  wrist partner (b, b ^ 1), so theta5 may pass through 0 (docs/executable.md's wrist crossing).
- Edges: between 26-neighbours, from branch b to b or b ^ 1, when (1) every joint moves at most
  `rate` * |dp| and (2) the IK at the edge's midpoint, on b or b ^ 1, is within MIDPOINT_TOLERANCE
  of the mean of the two ends on every joint (a jump inside the edge, a wrist flip or a branch
  change, fails this even where it is small enough for (1)). rate starts at 20 rad/m (at most
  0.6 rad per 3 cm edge) and is lowered to 0.02 * 999 / L when a path of length L found at that
  rate breaks the executable rule's step limit (0.02 rad per sample at 1000 samples, i.e. a joint
  rate of 19.98 / L rad/m whatever the sampling).
- A and B: extra nodes per valid branch with their exact IK, joined by the same two tests to the
  grid points within sqrt(3) h of them.
- Obstacles: a node is open in tier "delta" when the whole arm (robot.arm_clearance, every link
  capsule) and the tool point clear every box by >= safe distance, in tier "touch" when by > 0.
- Verdict: connected components (scipy.sparse.csgraph.connected_components) of the open nodes;
  solvable when some configuration has an A node and a B node in one component (tier "delta"
  first, then "touch"). Otherwise a coarse reason: endpoint-invalid, no-shared-configuration,
  endpoint-in-collision, no-corridor (A and B apart even without boxes) or obstacles-cut.
- Verification: every "solvable" is backed by a path: Dijkstra over that component (cost =
  length + JOINT_WEIGHT * joint distance), resampled at 1000 points by arc length, and judged by
  bezga.analyse_path (executable and whole-arm clearance > 0), as roadmap_answers.py judges the
  roadmap's answers.

Writes bench/results/independent-check-<set>-h<cm>cm.csv (and .json: the verified polylines, A to B,
for replaying with analyse_path after resampling at 1000 points); with --roadmap-csv (default: the set's
roadmap-answers CSV when it exists) prints the query-by-query agreement with the roadmap.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from queries import QUERY_FILE, load
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

import bezga

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent / "results"

START_RATE = 20.0  # rad/m: at most 0.6 rad per 3 cm edge
MIDPOINT_TOLERANCE = 0.15  # rad: a jump of ~0.3 rad or more inside an edge fails the midpoint test
JOINT_WEIGHT = 0.05  # m per rad in the path cost: prefer calm joint motion among equal lengths
CHECK_POINTS = 1000  # samples of the verified path, as roadmap_answers.py judges paths
MAX_CHECK_ROUNDS = 40  # search + check rounds per tier
NODE_BAN_AFTER = 10  # failed checks after which a failure bans the neighbouring path edges too
TIERS = ("delta", "touch")  # clearance >= safe distance, then > 0
REPAIRS = ("report", "walk")  # how a failed check picks the edges to remove (verified_path)


# --------------------------------------------------------------------------------------------
# Angles: the alternative within limits, differences that respect full-turn joints.


@dataclass(frozen=True)
class JointModel:
    lower: np.ndarray
    upper: np.ndarray
    full_turn: np.ndarray  # joints whose limits span more than a full turn: compared modulo 2 pi

    @classmethod
    def of(cls, robot) -> JointModel:
        limits = robot.to_dict()["limits"]
        lower, upper = np.array(limits["lower"]), np.array(limits["upper"])
        return cls(lower, upper, upper - lower > 2 * math.pi + 1e-9)

    def within_limits(self, q: np.ndarray) -> np.ndarray:
        """Each angle moved by 2 pi k to its alternative in [lower, lower + 2 pi) (the one within the
        limits when the branch is valid); full-turn joints are left as they are."""
        shifted = self.lower + np.mod(q - self.lower, 2 * math.pi)
        return np.where(self.full_turn, q, shifted)

    def difference(self, qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
        d = qb - qa
        return np.where(self.full_turn, np.mod(d + math.pi, 2 * math.pi) - math.pi, d)


def tool_poses(points: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    T = np.tile(np.eye(4), (len(points), 1, 1))
    T[:, :3, :3] = rotation
    T[:, :3, 3] = points
    return T


def branch_angles(robot, joints: JointModel, points: np.ndarray, rotation: np.ndarray):
    """(N, 8, 6) angles within limits and (N, 8) validity of tool positions at one rotation."""
    q, valid = robot.ik(tool_poses(points, rotation))
    return joints.within_limits(q), valid


# --------------------------------------------------------------------------------------------
# The grid and its obstacle-free graph, per (rotation, h).

NEIGHBOURS = np.array(
    [(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1) if (i, j, k) > (0, 0, 0)]
)  # 13 half-directions: each edge once
PARTNER = np.arange(8) ^ 1


def wrist_offset(robot) -> np.ndarray:
    """The wrist centre (frame 5's origin) in tool coordinates; the same at every configuration."""
    q0 = np.zeros(6)
    tool, wrist = robot.fk(q0), robot.frames(q0)[5]
    return tool[:3, :3].T @ (wrist[:3, 3] - tool[:3, 3])


def wrist_reach(robot) -> tuple[np.ndarray, float]:
    """A ball that holds every wrist centre: around the shoulder height, radius |a1| plus the
    fixed distances between the origins of frames 1-4 (D-H: |o_i - o_(i-1)| = sqrt(a_i^2 + d_i^2))."""
    dh = robot.to_dict()["dh"]
    a, d = np.abs(dh["a"]), np.abs(dh["d"])
    radius = a[0] + sum(math.hypot(a[i], d[i]) for i in (1, 2, 3))
    return np.array([0.0, 0.0, d[0]]), radius


@dataclass
class Grid:
    h: float
    rotation: np.ndarray
    points: np.ndarray  # (P, 3) tool positions
    ijk: np.ndarray  # (P, 3) lattice indices
    angles: np.ndarray  # (P, 8, 6)
    valid: np.ndarray  # (P, 8)
    node_of: np.ndarray  # (P, 8) node id, -1 where invalid
    node_point: np.ndarray  # (nodes,) grid point of each node
    node_branch: np.ndarray  # (nodes,)
    edges: np.ndarray  # (E, 2) node ids
    edge_rate: np.ndarray  # (E,) largest joint move per metre
    edge_length: np.ndarray  # (E,) m
    edge_joint: np.ndarray  # (E,) joint-space distance, rad
    build_s: float = 0.0

    @property
    def nodes(self) -> int:
        return len(self.node_point)


def lattice_points(robot, rotation, h):
    centre, radius = wrist_reach(robot)
    shift = rotation @ -wrist_offset(robot)  # tool position = wrist centre + shift
    low = np.floor((centre + shift - radius - h) / h).astype(int)
    high = np.ceil((centre + shift + radius + h) / h).astype(int)
    axes = [np.arange(lo, hi + 1) for lo, hi in zip(low, high)]
    ijk = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    points = ijk * h
    keep = np.linalg.norm(points - shift - centre, axis=1) <= radius + h
    return ijk[keep], points[keep]


class Lookup:
    """Grid point id of lattice indices (-1 outside the grid)."""

    def __init__(self, ijk: np.ndarray):
        self.low = ijk.min(axis=0) - 1
        shape = ijk.max(axis=0) - self.low + 2
        self.table = np.full(tuple(shape), -1, dtype=np.int64)
        self.table[tuple((ijk - self.low).T)] = np.arange(len(ijk))

    def __call__(self, ijk: np.ndarray) -> np.ndarray:
        at = ijk - self.low
        inside = np.all((at >= 0) & (at < self.table.shape), axis=1)
        out = np.full(len(ijk), -1, dtype=np.int64)
        out[inside] = self.table[tuple(at[inside].T)]
        return out


def continuous_pairs(joints: JointModel, qa, va, qb, vb, qm, vm, length, rate):
    """Which (a, b) pairs are joined: qa, qb (n, 6) at the ends, qm (n, 2, 6) the midpoint's angles
    on the two branches of the configuration, vm (n, 2). Returns (ok, largest rate, joint distance)."""
    d = joints.difference(qa, qb)
    largest = np.abs(d).max(axis=-1) / length
    expected = qa + 0.5 * d
    deviation = np.abs(joints.difference(expected[:, None, :], qm)).max(axis=-1)  # (n, 2)
    midpoint_ok = (vm & (deviation <= MIDPOINT_TOLERANCE)).any(axis=-1)
    ok = va & vb & (largest <= rate) & midpoint_ok
    return ok, largest, np.linalg.norm(d, axis=-1)


def grid_edges(robot, joints, rotation, h, points, ijk, angles, valid, node_of):
    lookup = Lookup(ijk)
    parts = []
    for offset in NEIGHBOURS:
        there = lookup(ijk + offset)
        here = np.flatnonzero(there >= 0)
        there = there[here]
        if not len(here):
            continue
        length = h * float(np.linalg.norm(offset))
        qm, vm = branch_angles(robot, joints, 0.5 * (points[here] + points[there]), rotation)
        for b in range(8):
            for c in (b, b ^ 1):  # same branch, or across the wrist to its partner
                both = valid[here, b] & valid[there, c]
                a_idx, b_idx = here[both], there[both]
                if not len(a_idx):
                    continue
                mid = np.flatnonzero(both)
                ok, rate, joint = continuous_pairs(
                    joints,
                    angles[a_idx, b],
                    True,
                    angles[b_idx, c],
                    True,
                    qm[mid][:, [b, b ^ 1]],
                    vm[mid][:, [b, b ^ 1]],
                    length,
                    START_RATE,
                )
                parts.append(
                    (node_of[a_idx[ok], b], node_of[b_idx[ok], c], rate[ok], np.full(ok.sum(), length), joint[ok])
                )
    a, b, rate, length, joint = (np.concatenate(x) for x in zip(*parts))
    return np.stack([a, b], axis=1), rate, length, joint


def build_grid(robot, rotation, h) -> Grid:
    began = time.perf_counter()
    joints = JointModel.of(robot)
    ijk, points = lattice_points(robot, rotation, h)
    angles, valid = branch_angles(robot, joints, points, rotation)
    keep = valid.any(axis=1)  # points no branch reaches carry no node
    ijk, points, angles, valid = ijk[keep], points[keep], angles[keep], valid[keep]
    node_of = np.full(valid.shape, -1, dtype=np.int64)
    node_point, node_branch = np.nonzero(valid)
    node_of[node_point, node_branch] = np.arange(len(node_point))
    edges, rate, length, joint = grid_edges(robot, joints, rotation, h, points, ijk, angles, valid, node_of)
    return Grid(
        h,
        rotation,
        points,
        ijk,
        angles,
        valid,
        node_of,
        node_point,
        node_branch,
        edges,
        rate,
        length,
        joint,
        time.perf_counter() - began,
    )


_GRIDS: dict = {}


def grid_for(robot, rpy, h) -> tuple[Grid, bool]:
    key = (tuple(np.round(rpy, 12)), h)
    cached = key in _GRIDS
    if not cached:
        _GRIDS[key] = build_grid(robot, bezga.rotation_from_rpy(rpy), h)
    return _GRIDS[key], cached


# --------------------------------------------------------------------------------------------
# One query.


@dataclass
class EndNodes:
    """A's (or B's) nodes: per branch its angles, validity, clearance, and its edges to the grid."""

    point: np.ndarray
    angles: np.ndarray  # (8, 6)
    valid: np.ndarray  # (8,)
    clearance: np.ndarray  # (8,)
    edges: np.ndarray  # (k, 2): branch, grid node
    rate: np.ndarray
    length: np.ndarray
    joint: np.ndarray


def clearance_of(robot, q: np.ndarray, tool_points: np.ndarray, boxes) -> np.ndarray:
    """Whole-arm clearance (every link capsule) and the tool point's, against every box; +inf without."""
    if not boxes:
        return np.full(len(q), np.inf)
    arm = robot.arm_clearance(q, boxes)
    tool = np.full(len(q), np.inf)
    for box in boxes:
        gap = np.maximum(np.maximum(np.asarray(box.min) - tool_points, tool_points - np.asarray(box.max)), 0.0)
        tool = np.minimum(tool, np.linalg.norm(gap, axis=1))
    return np.minimum(arm, tool)


def end_nodes(robot, joints, grid: Grid, point, boxes) -> EndNodes:
    point = np.asarray(point, float)
    angles, valid = branch_angles(robot, joints, point[None], grid.rotation)
    angles, valid = angles[0], valid[0]
    q = np.where(valid[:, None], angles, 0.0)
    clearance = np.where(valid, clearance_of(robot, q, np.repeat(point[None], 8, 0), boxes), -np.inf)
    near = np.flatnonzero(np.linalg.norm(grid.points - point, axis=1) <= math.sqrt(3) * grid.h + 1e-12)
    parts = []
    if len(near):
        length = np.maximum(np.linalg.norm(grid.points[near] - point, axis=1), 1e-9)
        qm, vm = branch_angles(robot, joints, 0.5 * (grid.points[near] + point), grid.rotation)
        for b in np.flatnonzero(valid):
            for c in (b, b ^ 1):
                ok, rate, joint = continuous_pairs(
                    joints,
                    np.repeat(angles[b][None], len(near), 0),
                    True,
                    grid.angles[near, c],
                    grid.valid[near, c],
                    qm[:, [b, b ^ 1]],
                    vm[:, [b, b ^ 1]],
                    length,
                    START_RATE,
                )
                parts.append((np.full(ok.sum(), b), grid.node_of[near[ok], c], rate[ok], length[ok], joint[ok]))
    if parts:
        b, n, rate, length, joint = (np.concatenate(x) for x in zip(*parts))
    else:
        b = n = np.zeros(0, np.int64)
        rate = length = joint = np.zeros(0)
    return EndNodes(point, angles, valid, clearance, np.stack([b, n], axis=1), rate, length, joint)


def open_mask(clearance: np.ndarray, tier: str | None, delta: float) -> np.ndarray:
    if tier is None:  # obstacles ignored
        return np.ones(clearance.shape, bool)
    return clearance >= delta - 1e-12 if tier == "delta" else clearance > 0.0


def query_graph(grid: Grid, ends: tuple[EndNodes, EndNodes], node_clear, tier, delta, rate) -> tuple:
    """The grid's nodes plus 8 A nodes (ids n..n+7) and 8 B nodes (n+8..n+15), restricted to the
    open nodes and the edges of rate <= rate: (symmetric CSR of costs, A ids, B ids; -1 = closed)."""
    n = grid.nodes
    a, b = ends
    open_nodes = np.concatenate(
        [
            open_mask(node_clear, tier, delta),
            a.valid & open_mask(a.clearance, tier, delta),
            b.valid & open_mask(b.clearance, tier, delta),
        ]
    )
    rows, cols, cost = [grid.edges[:, 0]], [grid.edges[:, 1]], [grid.edge_length + JOINT_WEIGHT * grid.edge_joint]
    rates = [grid.edge_rate]
    for e, end in enumerate(ends):
        rows.append(n + 8 * e + end.edges[:, 0])
        cols.append(end.edges[:, 1])
        cost.append(end.length + JOINT_WEIGHT * end.joint)
        rates.append(end.rate)
    rows, cols, cost, rates = (np.concatenate(x) for x in (rows, cols, cost, rates))
    keep = open_nodes[rows] & open_nodes[cols] & (rates <= rate)
    rows, cols, cost = rows[keep], cols[keep], np.maximum(cost[keep], 1e-12)
    matrix = coo_matrix(
        (np.concatenate([cost, cost]), (np.concatenate([rows, cols]), np.concatenate([cols, rows]))),
        shape=(n + 16, n + 16),
    ).tocsr()
    ids = np.arange(8)
    return matrix, np.where(open_nodes[n + ids], n + ids, -1), np.where(open_nodes[n + 8 + ids], n + 8 + ids, -1)


def shared_configuration(a: EndNodes, b: EndNodes) -> np.ndarray:
    """(4,) whether arm configuration k (branches 2k, 2k + 1) is valid at A and at B."""
    return a.valid.reshape(4, 2).any(axis=1) & b.valid.reshape(4, 2).any(axis=1)


def connecting_pair(matrix, a_ids, b_ids) -> tuple[int, int] | None:
    """An (A node, B node) pair of one configuration in one connected component, or None."""
    _, labels = connected_components(matrix, directed=False)
    for k in range(4):
        for x in a_ids[2 * k : 2 * k + 2]:
            for y in b_ids[2 * k : 2 * k + 2]:
                if x >= 0 and y >= 0 and labels[x] == labels[y]:
                    return int(x), int(y)
    return None


def node_positions(grid: Grid, ends, ids: np.ndarray) -> np.ndarray:
    n = grid.nodes
    out = np.empty((len(ids), 3))
    grid_ids = ids < n
    out[grid_ids] = grid.points[grid.node_point[ids[grid_ids]]]
    for e, end in enumerate(ends):
        out[(ids >= n + 8 * e) & (ids < n + 8 * e + 8)] = end.point
    return out


def shortest_path(matrix, source: int, target: int) -> np.ndarray:
    _, predecessors = dijkstra(matrix, directed=False, indices=source, return_predecessors=True)
    path = [target]
    while path[-1] != source:
        path.append(int(predecessors[path[-1]]))
    return np.array(path[::-1])


def resample(polyline: np.ndarray, count: int) -> np.ndarray:
    """count points equally spaced in arc length along the polyline, its ends exact."""
    cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(polyline, axis=0), axis=1))])
    s = np.linspace(0.0, cumulative[-1], count)
    out = np.stack([np.interp(s, cumulative, polyline[:, a]) for a in range(3)], axis=1)
    out[0], out[-1] = polyline[0], polyline[-1]
    return out


def node_angles(grid: Grid, ends, ids: np.ndarray) -> np.ndarray:
    n = grid.nodes
    out = np.empty((len(ids), 6))
    grid_ids = ids < n
    out[grid_ids] = grid.angles[grid.node_point[ids[grid_ids]], grid.node_branch[ids[grid_ids]]]
    for i in np.flatnonzero(~grid_ids):
        end = ends[(ids[i] - n) // 8]
        out[i] = end.angles[(ids[i] - n) % 8]
    return out


def walk_break(
    robot, joints: JointModel, samples: np.ndarray, rotation, start_angles, configuration: int, boxes
) -> int:
    """Our own walk of the resampled path on one arm configuration: at each sample the branch of
    the pair (2k, 2k + 1) nearest the previous angles; the first sample where every joint cannot
    stay within the step limit of 0.02 * 999 / (n - 1) rad, or where the arm touches a box; -1 when
    none. It locates a failure on the configuration the path was planned on (analyse_path reports
    the best branch, which may be another one)."""
    n = len(samples)
    limit = 0.02 * (CHECK_POINTS - 1) / (n - 1)
    q, valid = branch_angles(robot, joints, samples, rotation)
    pair = [2 * configuration, 2 * configuration + 1]
    current = start_angles
    walked = np.empty((n, 6))
    walked[0] = current
    for i in range(1, n):
        steps = np.abs(joints.difference(current[None], q[i, pair])).max(axis=1)
        steps[~valid[i, pair]] = np.inf
        c = int(np.argmin(steps))
        if steps[c] > limit:
            return i
        current = walked[i] = q[i, pair[c]]
    if boxes:
        touching = np.flatnonzero(clearance_of(robot, walked, samples, boxes) <= 0.0)
        if len(touching):
            return int(touching[0])
    return -1


def edges_at(polyline: np.ndarray, sample_indices) -> list[int]:
    """The polyline edges (i: points i, i + 1) that hold these of the CHECK_POINTS samples."""
    n = CHECK_POINTS
    cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(polyline, axis=0), axis=1))])
    s = cumulative[-1] * np.clip(np.array(sample_indices), 0, n - 1) / (n - 1)
    return sorted(set(np.clip(np.searchsorted(cumulative, s, side="right") - 1, 0, len(polyline) - 2).tolist()))


def failing_edges(report, polyline: np.ndarray) -> list[int]:
    """The polyline edges (i: points i, i + 1) around the sample where the check of the resampled
    path breaks: a branch break, a deviation between samples, or the arm touching a box."""
    if report.coverage < 1.0:
        first, last = report.stretch
        at = [first - 1, first] if first > 0 else [last, last + 1]
    elif not report.within_precision:
        worst = (
            report.position_deviation_index
            if report.position_deviation > report.position_precision
            else report.orientation_deviation_index
            if report.orientation_deviation > report.orientation_precision
            else report.unresolved_index
        )
        at = [worst, worst + 1]
    else:
        at = [report.arm_clearance_index]
    return edges_at(polyline, at)


@dataclass
class Found:
    ids: np.ndarray | None  # node path A ... B that passed the check, None when none did
    report: object = None
    length: float = math.nan
    rate: float = START_RATE
    failed_checks: int = 0


def verified_path(robot, query, grid, ends, node_clear, tier, delta, repair) -> Found:
    """Search, check with analyse_path, and on a failure remove the edges where it broke (or, when
    the path moved a joint faster than its length allows, lower the rate) and search again.
    repair "report": the edges where analyse_path's best branch breaks; "walk": those and the
    edges where our own walk on the planned configuration breaks, and after NODE_BAN_AFTER
    failures their neighbours too. Neither is complete: two heuristics, tried in turn."""
    rate, banned, failed = START_RATE, [], 0
    matrix, a_ids, b_ids = query_graph(grid, ends, node_clear, tier, delta, rate)
    for _ in range(MAX_CHECK_ROUNDS):
        pair = connecting_pair(matrix, a_ids, b_ids)
        if pair is None:
            break
        ids = shortest_path(matrix, *pair)
        polyline = node_positions(grid, ends, ids)
        samples = resample(polyline, CHECK_POINTS)
        report = bezga.analyse_path(robot, samples, rpy=query.rpy, obstacles=list(query.boxes), safe_distance=delta)
        steps = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
        length = float(steps.sum())
        if report.executable and report.arm_clearance > 0.0:
            return Found(ids, report, length, rate, failed)
        failed += 1
        allowed = 0.02 * (CHECK_POINTS - 1) / length  # the step limit as a joint rate per metre of tool path
        path_rate = float((np.abs(np.diff(node_angles(grid, ends, ids), axis=0)).max(axis=1) / steps).max())
        if report.coverage < 1.0 and path_rate > allowed:
            rate = 0.95 * allowed  # ask for a calmer path; the banned edges stay banned
            matrix, a_ids, b_ids = query_graph(grid, ends, node_clear, tier, delta, rate)
        else:
            where = set(failing_edges(report, polyline))
            if repair == "walk":
                a_branch = (ids[0] - grid.nodes) % 8
                at = walk_break(
                    robot,
                    JointModel.of(robot),
                    samples,
                    grid.rotation,
                    ends[0].angles[a_branch],
                    a_branch // 2,
                    list(query.boxes),
                )
                where |= set(edges_at(polyline, [at - 1, at]) if at >= 0 else [])
            if (
                repair == "walk" and failed > NODE_BAN_AFTER
            ):  # edge by edge is slow through a wide bad patch: close its grid nodes
                where |= {e - 1 for e in where if e > 0} | {e + 1 for e in where if e + 2 < len(ids)}
            banned += [(int(ids[e]), int(ids[e + 1])) for e in sorted(where)]
        for u, v in banned:
            if matrix[u, v] != 0:  # after a rebuild at a lower rate the edge may be gone already
                matrix[u, v] = matrix[v, u] = 0.0
        matrix.eliminate_zeros()
    return Found(None, failed_checks=failed)


def coarse_reason(grid, ends, node_clear, delta, rate) -> str:
    """Why no configuration connects A and B at tier "touch"."""
    a, b = ends
    if not a.valid.any() or not b.valid.any():
        return "endpoint-invalid"
    shared = shared_configuration(a, b)
    if not shared.any():
        return "no-shared-configuration"
    clear_a = (a.valid & (a.clearance > 0)).reshape(4, 2).any(axis=1)
    clear_b = (b.valid & (b.clearance > 0)).reshape(4, 2).any(axis=1)
    if not (shared & clear_a & clear_b).any():
        return "endpoint-in-collision"
    if connecting_pair(*query_graph(grid, ends, node_clear, None, delta, rate)) is None:
        return "no-corridor"
    return "obstacles-cut"


def check_query(robot, query, safe_distance, h) -> dict:
    began = time.perf_counter()
    grid, cached = grid_for(robot, query.rpy, h)
    joints = JointModel.of(robot)
    boxes = list(query.boxes)
    node_q = grid.angles[grid.node_point, grid.node_branch]
    node_clear = clearance_of(robot, node_q, grid.points[grid.node_point], boxes)
    ends = (end_nodes(robot, joints, grid, query.start, boxes), end_nodes(robot, joints, grid, query.goal, boxes))
    row = {
        "index": query.index,
        "boxes": len(boxes),
        "rpy": " ".join(f"{x:.4f}" for x in query.rpy),
        "h": h,
        "grid_points": len(grid.points),
        "nodes": grid.nodes,
        "edges": len(grid.edges),
        "grid_build_s": 0.0 if cached else grid.build_s,
    }
    failed_checks = 0
    for tier, repair in [(t, r) for t in (TIERS if boxes else TIERS[:1]) for r in REPAIRS]:  # no boxes: one graph
        found = verified_path(robot, query, grid, ends, node_clear, tier, safe_distance, repair)
        failed_checks += found.failed_checks
        if found.ids is None and found.failed_checks == 0:
            continue  # not connected at this tier: the other repair would find the same
        if found.ids is not None:
            report = found.report
            return row | {
                "verdict": "solvable",
                "code": f"solvable-{tier}",
                "repair": repair,
                "rate": found.rate,
                "configuration": int(((found.ids[0] - grid.nodes) % 8) // 2),
                "path_nodes": len(found.ids),
                "path_length": found.length,
                "failed_checks": failed_checks,
                "verified": True,
                "analyse_executable": bool(report.executable),
                "analyse_coverage": float(report.coverage),
                "analyse_clearance": float(report.arm_clearance),
                "check_s": time.perf_counter() - began,
                "polyline": node_positions(grid, ends, found.ids),
            }
    # Connected at some tier but no path passed the check: no verified path at this resolution.
    code = (
        "every-path-fails-check" if failed_checks else coarse_reason(grid, ends, node_clear, safe_distance, START_RATE)
    )
    return row | {
        "verdict": "unsolvable",
        "code": code,
        "repair": "",
        "rate": math.nan,
        "configuration": -1,
        "path_nodes": 0,
        "path_length": math.nan,
        "failed_checks": failed_checks,
        "verified": False,
        "analyse_executable": False,
        "analyse_coverage": math.nan,
        "analyse_clearance": math.nan,
        "check_s": time.perf_counter() - began,
    }


# --------------------------------------------------------------------------------------------
# Agreement with the roadmap.


def roadmap_verdicts(path: Path) -> dict[int, tuple[str, bool]]:
    with path.open() as f:
        return {int(r["index"]): (r["roadmap_code"], r["roadmap_code"] == "solvable") for r in csv.DictReader(f)}


def agreement(rows, roadmap) -> str:
    cells = Counter()
    disagreements = []
    for r in rows:
        code, road = roadmap[r["index"]]
        mine = r["verdict"] == "solvable"
        cells[(road, mine)] += 1
        if road != mine:
            disagreements.append(
                f"query {r['index']}: roadmap {code}, independent {r['code']}"
                + (f" (verified {r['verified']:d}, length {r['path_length']:.2f} m)" if mine else "")
            )
    lines = [
        "| roadmap \\ independent | solvable | unsolvable |",
        "|---|---:|---:|",
        f"| solvable | {cells[(True, True)]} | {cells[(True, False)]} |",
        f"| unsolvable | {cells[(False, True)]} | {cells[(False, False)]} |",
        "",
    ]
    return "\n".join(lines + (disagreements or ["no disagreement"]))


def write_results(rows, path: Path) -> None:
    """The per-query CSV, and beside it (.json) the verified paths, so that a disagreement's path can be replayed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = [k for k in rows[0] if k != "polyline"]
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, columns, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    paths = {str(r["index"]): np.round(r["polyline"], 6).tolist() for r in rows if "polyline" in r}
    path.with_suffix(".json").write_text(json.dumps({"polylines": paths}, separators=(",", ":")) + "\n")


def replay(robot, header, queries, saved: Path, indices) -> None:
    """analyse_path's summary of saved verified polylines (resampled at 1000 points), e.g. a disagreement's."""
    polylines = json.loads(saved.read_text())["polylines"]
    for i in indices:
        q = queries[i]
        samples = resample(np.array(polylines[str(i)]), CHECK_POINTS)
        report = bezga.analyse_path(
            robot, samples, rpy=q.rpy, obstacles=list(q.boxes), safe_distance=header["safe_distance"]
        )
        print(f"query {i} (rpy {q.rpy}, {len(q.boxes)} boxes), {len(polylines[str(i)])} vertices: {report.summary()}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--file", type=Path, default=QUERY_FILE)
    parser.add_argument("--resolution", type=float, default=0.03, help="grid step h, m")
    parser.add_argument(
        "--csv", type=Path, default=None, help="default: bench/results/independent-check-<set>-h<cm>cm.csv"
    )
    parser.add_argument(
        "--roadmap-csv", type=Path, default=None, help="default: bench/results/roadmap-answers-<set>.csv"
    )
    parser.add_argument("--only", type=int, nargs="+", default=None, help="just these query indices (no CSV)")
    parser.add_argument(
        "--rounds", type=int, default=MAX_CHECK_ROUNDS, help="search + check rounds per tier and repair"
    )
    parser.add_argument(
        "--replay",
        type=int,
        nargs="+",
        default=None,
        help="judge these queries' saved polylines (the CSV's .json) with analyse_path, nothing else",
    )
    args = parser.parse_args(argv)
    globals()["MAX_CHECK_ROUNDS"] = args.rounds  # the module's setting, read by verified_path
    name = args.file.stem.removeprefix("queries-")
    if args.csv is None and args.only is None and args.replay is None:
        args.csv = RESULTS / f"independent-check-{name}-h{args.resolution * 100:g}cm.csv"
    roadmap_csv = args.roadmap_csv or RESULTS / f"roadmap-answers-{name}.csv"
    header, queries = load(args.file)
    robot = bezga.Robot.preset(header["preset"])
    if args.replay:
        replay(
            robot,
            header,
            queries,
            (args.csv or RESULTS / f"independent-check-{name}-h{args.resolution * 100:g}cm.csv").with_suffix(".json"),
            args.replay,
        )
        return 0
    rows = []
    for q in [q for q in queries if q.index in args.only] if args.only else queries:
        rows.append(check_query(robot, q, header["safe_distance"], args.resolution))
        r = rows[-1]
        print(
            f"query {q.index:3d}: {r['code']:<24} verified {r['verified']:d} {r['check_s'] * 1e3:8.1f} ms",
            file=sys.stderr,
            flush=True,
        )
    if args.csv is not None:
        write_results(rows, args.csv)
    solvable = [r for r in rows if r["verdict"] == "solvable"]
    times = [r["check_s"] for r in rows]
    builds = ", ".join(f"{r['grid_build_s']:.1f}" for r in rows if r["grid_build_s"] > 0)
    print(
        f"{args.file.name}, h = {args.resolution * 100:g} cm, bezga {bezga.__version__}: {len(solvable)} solvable "
        f"({sum(r['verified'] for r in solvable)} verified by analyse_path), {len(rows) - len(solvable)} unsolvable; "
        f"per query median {np.median(times):.2f} s, total {sum(times):.0f} s (grid builds "
        f"{builds} s)\n"
    )
    print("| independent verdict | queries |\n|---|---:|")
    for code, count in Counter(r["code"] for r in rows).most_common():
        print(f"| {code} | {count} |")
    unverified = [r["index"] for r in solvable if not r["verified"]]
    print(f"\nsolvable but not verified: {unverified or 'none'}")
    if roadmap_csv.exists():
        print("\n" + agreement(rows, roadmap_verdicts(roadmap_csv)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
