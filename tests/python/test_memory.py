"""Memory (docs/reliability.md): planning 1,000 small problems in a loop does not grow
resident memory. LeakSanitizer covers the C++ suite (scripts/test.sh, ASan build); this covers
the bindings and the Python layer around them.
"""

from __future__ import annotations

import gc
import os

import numpy as np
from conftest import SEED_A, SEED_B

import bezga

PAGE = os.sysconf("SC_PAGE_SIZE")
ALLOWED_GROWTH = 5 * 2**20  # bytes; room for allocator noise (measured: under 0.1 MB)


def resident_bytes() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * PAGE


class Stop(Exception):
    pass


def stop_at_two(generation, best, mean):
    if generation == 2:
        raise Stop


def plan_many(robot, count: int, obstacle: bezga.Box) -> int:
    """count small plans, each with its own Planner, some stopped by their callback (False or an
    exception that carries the partial result), plus ik/validity calls; returns a checksum."""
    checksum = 0
    for i in range(count):
        scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=50, obstacles=(obstacle,) if i % 2 else ())
        # threads=1: on a loaded 2-core machine an OpenMP team waits for its second thread at every generation.
        planner = bezga.Planner(robot, scene, bezga.GAConfig(population=10, generations=3, seed=i, threads=1))
        progress = [None, lambda g, b, m: None, lambda g, b, m: g < 2, stop_at_two][i % 4]
        try:
            result = planner.plan(2 + i % 3, progress=progress)
        except Stop as stop:
            result = stop.partial_result
        checksum += result.total_available
        if i % 10 == 0:
            q, valid = robot.ik(robot.fk(result.joint_angles[~np.isnan(result.joint_angles).any(axis=1)]))
            checksum += int(valid.sum()) + int(robot.validity(result.path).sum())
    return checksum


def test_a_thousand_plans_do_not_grow_resident_memory(limited):
    obstacle = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))
    plan_many(limited, 100, obstacle)  # warm-up: caches, arenas, lazily created objects
    gc.collect()
    before = resident_bytes()
    checksum = plan_many(limited, 1000, obstacle)
    gc.collect()
    growth = resident_bytes() - before
    assert checksum > 0
    # Keeping one result per plan (a path of 50 points, flags, joint angles: about 5 kB) adds
    # 5.1 MB here (measured), just over the bound; a leaked Planner or exception adds more.
    assert growth < ALLOWED_GROWTH, f"resident memory grew by {growth / 2**20:.1f} MB over 1000 plans"


def test_the_measure_sees_a_leak():
    """The same measure does notice memory that is kept: without this, the test above could pass blind."""
    gc.collect()
    before = resident_bytes()
    # One block of 40 MB: above glibc's largest mmap threshold (32 MB), so it is fresh memory
    # whatever the heap already holds (smaller blocks may reuse freed, resident heap), and touched.
    kept = np.ones(40 * 2**20 // 8)
    assert resident_bytes() - before > 1.5 * ALLOWED_GROWTH
    del kept
