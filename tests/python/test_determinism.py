"""Determinism under load (docs/reliability.md): the same seed gives bit-identical
PlanResults whatever the OpenMP thread count (OMP_NUM_THREADS in a fresh process, so that the
runtime reads it, and GAConfig(threads=...)), and with the other core kept busy.

Each run's result is reduced to a SHA-256 of every field's exact bytes (wall time and the
thread count excepted), printed by a subprocess; equal digests mean bitwise-equal results.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

# The child: plan three problems (obstacle or not, orders 2..4, arc length or equal t) and print
# one digest per plan; argv[1] is GAConfig.threads (0 = OpenMP's default, i.e. OMP_NUM_THREADS).
CHILD = textwrap.dedent("""
    import dataclasses, hashlib, sys
    import numpy as np
    import bezga

    def digest(result):
        h = hashlib.sha256()
        for field in dataclasses.fields(result):
            if field.name in ("wall_time", "threads"):
                continue
            value = getattr(result, field.name)
            h.update(field.name.encode())
            if isinstance(value, np.ndarray):
                h.update(str(value.dtype).encode() + str(value.shape).encode() + np.ascontiguousarray(value).tobytes())
            else:
                h.update(repr(value).encode())
        return h.hexdigest()

    threads = int(sys.argv[1])
    robot = bezga.Robot.preset("paper-limited")
    box = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))
    for order, obstacles, arc in ((2, (), False), (3, (box,), True), (4, (box,), False)):
        scene = bezga.Scenario(start=(-0.1, 0.2, 0.7), goal=(0.3, -0.1, 0.4), points=250, obstacles=obstacles,
                               arc_length=arc)
        ga = bezga.GAConfig(population=24, generations=12, seed=11 + order, threads=threads)
        result = bezga.Planner(robot, scene, ga).plan(order)
        print(order, result.threads, digest(result))
""")


def run_child(omp_threads: int, ga_threads: int = 0) -> list[tuple[str, int, str]]:
    env = {**os.environ, "OMP_NUM_THREADS": str(omp_threads), "OMP_WAIT_POLICY": "passive"}
    done = subprocess.run(
        [sys.executable, "-c", CHILD, str(ga_threads)],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    rows = [line.split() for line in done.stdout.splitlines()]
    assert len(rows) == 3, done.stdout
    return [(order, int(threads), digest) for order, threads, digest in rows]


def digests(rows):
    return [(order, digest) for order, _, digest in rows]


@pytest.fixture(scope="module")
def one_thread():
    rows = run_child(1)
    assert all(threads == 1 for _, threads, _ in rows)  # OMP_NUM_THREADS took effect
    return rows


@pytest.mark.parametrize("omp_threads", [2, 4])
def test_omp_num_threads_does_not_change_the_result(one_thread, omp_threads):
    rows = run_child(omp_threads)
    assert all(threads == omp_threads for _, threads, _ in rows)
    assert digests(rows) == digests(one_thread)


def test_ga_threads_does_not_change_the_result(one_thread):
    for ga_threads in (1, 2, 4):
        rows = run_child(1, ga_threads)  # the explicit setting wins over OMP_NUM_THREADS=1
        assert all(threads == ga_threads for _, threads, _ in rows)
        assert digests(rows) == digests(one_thread)


def test_the_same_with_the_other_core_busy(one_thread):
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        for omp_threads in (2, 4):
            assert digests(run_child(omp_threads)) == digests(one_thread)
        assert busy.poll() is None, "the busy loop ended early: the load was not there"
    finally:
        busy.kill()
        busy.wait()


def test_a_different_seed_changes_the_digest(one_thread):
    """The digest is sensitive: without this, equal digests would prove nothing."""
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    child = CHILD.replace("seed=11 + order", "seed=12 + order")
    done = subprocess.run(
        [sys.executable, "-c", child, "0"], env=env, capture_output=True, text=True, timeout=120, check=True
    )
    other = [line.split()[2] for line in done.stdout.splitlines()]
    assert len(other) == 3 and all(a != b for a, (_, _, b) in zip(other, one_thread))
