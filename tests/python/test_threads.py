"""Thread safety (docs/reliability.md): Planner.plan, Robot.ik and Robot.fk called from
several Python threads at once give exactly, bit for bit, the results of sequential calls, and
the GIL is really released while the core works (shown by overlap in time, not by speed).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from conftest import SEED_A, SEED_B, random_joints

import bezga

OBSTACLE = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))


def same_plan(a: bezga.PlanResult, b: bezga.PlanResult) -> bool:
    """Bitwise equal in everything but the clock (arrays compared with array_equal by the dataclass ==)."""
    return dataclasses.replace(a, wall_time=0.0) == dataclasses.replace(b, wall_time=0.0)


def planners(robot, count: int, points: int = 120, population: int = 12, generations: int = 6):
    """Different problems: seeds, obstacles and thread counts vary."""
    out = []
    for i in range(count):
        scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=points, obstacles=(OBSTACLE,) if i % 2 else ())
        ga = bezga.GAConfig(population=population, generations=generations, seed=100 + i, threads=1 + i % 2)
        out.append(bezga.Planner(robot, scene, ga))
    return out


def run_together(jobs):
    """Run each job in its own thread, released at once by a barrier; re-raise the first error."""
    barrier = threading.Barrier(len(jobs))
    results, errors = [None] * len(jobs), []

    def worker(i):
        try:
            barrier.wait()
            results[i] = jobs[i]()
        except BaseException as exc:  # noqa: BLE001 - reported below, in the main thread
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(len(jobs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise errors[0]
    return results


def test_plan_ik_and_fk_in_threads_equal_sequential_calls(limited):
    plans = planners(limited, 4)
    q = random_joints(limited, 3000, seed=5)
    poses = limited.fk(q)
    reference = q[0]
    orders = (2, 3, 4, 3)

    expected_plans = [p.plan(order) for p, order in zip(plans, orders)]
    expected_fk = limited.fk(q)
    expected_q, expected_valid = limited.ik(poses, reference)

    jobs = [lambda p=p, order=order: p.plan(order) for p, order in zip(plans, orders)]
    jobs += [lambda: limited.fk(q), lambda: limited.ik(poses, reference), lambda: limited.ik(poses, reference)]
    for _ in range(2):  # twice: the second round runs with everything warm
        got = run_together(jobs)
        for expected, result in zip(expected_plans, got[:4]):
            assert same_plan(expected, result)
        np.testing.assert_array_equal(got[4], expected_fk)
        for ik_q, ik_valid in got[5:]:
            np.testing.assert_array_equal(ik_q, expected_q)  # NaN rows compare equal here
            np.testing.assert_array_equal(ik_valid, expected_valid)


def test_one_planner_shared_by_threads(limited):
    """The same Planner object used by several threads at once: each call is independent."""
    planner = planners(limited, 1)[0]
    expected = {order: planner.plan(order) for order in (2, 3, 5)}
    got = run_together([lambda order=order: (order, planner.plan(order)) for order in (2, 3, 5, 2, 3, 5)])
    for order, result in got:
        assert same_plan(expected[order], result)


def test_many_small_plans_in_a_thread_pool(limited):
    plans = planners(limited, 48, points=40, population=6, generations=3)
    expected = [p.plan(2 + i % 3) for i, p in enumerate(plans)]
    with ThreadPoolExecutor(max_workers=8) as pool:
        got = list(pool.map(lambda ip: ip[1].plan(2 + ip[0] % 3), enumerate(plans)))
    assert len(got) == len(expected)
    assert all(same_plan(a, b) for a, b in zip(expected, got))
    assert len({r.control_points.tobytes() for r in got}) > 1  # really different problems


def longest_stall(call) -> tuple[float, float]:
    """Run call() in a worker thread while the main thread ticks in pure Python.

    Returns (the call's duration, the longest stretch of it without a tick). A call that held
    the GIL would stall the main thread for about all of its duration; one that releases it,
    for scheduler slices only.
    """
    window = {}

    def timed():
        window["start"] = time.perf_counter()
        call()
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=timed)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        for _ in range(100):  # a little pure Python between ticks
            pass
    worker.join()
    start, end = window["start"], window["end"]
    marks = [start] + [t for t in ticks if start < t < end] + [end]
    return end - start, max(b - a for a, b in zip(marks, marks[1:]))


def test_python_runs_while_plan_works(limited):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=400)
    planner = bezga.Planner(limited, scene, bezga.GAConfig(population=40, generations=150, seed=1, threads=1))
    duration, stall = longest_stall(lambda: planner.plan(3))  # no progress callback: no Python inside
    assert duration > 0.05, "plan too short to show anything"
    assert stall < 0.5 * duration, (stall, duration)


def test_python_runs_while_ik_works(limited):
    q = random_joints(limited, 60000, seed=9)
    poses = limited.fk(q)
    # Five calls: one takes ~0.06 s on an idle core with the SIMD kernel, too short to show a stall.
    duration, stall = longest_stall(lambda: [limited.ik(poses, q[0]) for _ in range(5)])
    assert duration > 0.05, "ik too short to show anything"
    assert stall < 0.5 * duration, (stall, duration)


def test_two_plans_interleave_generations(limited):
    """Two plans in two threads: their progress callbacks interleave, and each plan's generations
    arrive in order with nothing lost."""
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=300)
    planner = bezga.Planner(limited, scene, bezga.GAConfig(population=30, generations=150, seed=2, threads=1))
    events, lock = [], threading.Lock()

    def plan(tag):
        def progress(generation, best, mean):
            with lock:
                events.append((tag, generation))

        return planner.plan(3, progress=progress)

    a, b = run_together([lambda: plan("a"), lambda: plan("b")])
    assert same_plan(a, b)
    assert [g for tag, g in events if tag == "a"] == list(range(1, 151))
    assert [g for tag, g in events if tag == "b"] == list(range(1, 151))
    tags = [tag for tag, _ in events]
    switches = sum(1 for x, y in zip(tags, tags[1:]) if x != y)
    assert switches >= 2, "one plan ran entirely before the other"
