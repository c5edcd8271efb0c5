"""Interrupted work (docs/reliability.md): a plan stopped by its progress callback, by
Planner.cancel() from another thread, or by SIGINT (in process, and to a real `bezga plan`)
returns within one generation of the request and leaves a complete, readable MCAP log of the
generations done, marked interrupted.

test_planner.py checks that each way of stopping works at all and test_log.py the log format
with synthetic results; this file measures how promptly real runs stop and reads their logs.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from conftest import SEED_A, SEED_B
from test_cli import small_run

import bezga
from bezga.io.log import read_log_bundle, write_log

ENDLESS = 1_000_000  # generations: the run only ends when it is stopped


@pytest.fixture(scope="module")
def scene():
    return bezga.Scenario(start=SEED_A, goal=SEED_B, points=150)


def endless_planner(robot, scene):
    return bezga.Planner(robot, scene, bezga.GAConfig(population=16, generations=ENDLESS, seed=4))


def check_logged(tmp_path, result, robot, scene, ga) -> None:
    """The partial result logs completely: read back equal, marked interrupted, one record per generation."""
    assert result.interrupted and result.generations_run >= 1
    assert len(result.fitness_history) == len(result.mean_fitness_history) == result.generations_run
    bundle = read_log_bundle(write_log(tmp_path / "partial.mcap", result, robot=robot, scenario=scene, ga=ga))
    assert bundle.run == "interrupted" and bundle.result == result
    np.testing.assert_array_equal(bundle.result.fitness_history, result.fitness_history)


class GenerationWatch:
    """A progress callback that records the last generation reported and, at `trigger`, wakes a
    thread that then stops the run and notes how far it had got at that moment."""

    def __init__(self, trigger: int):
        self.trigger, self.last, self.at_request = trigger, 0, None
        self.lock, self.reached = threading.Lock(), threading.Event()

    def __call__(self, generation, best, mean):
        with self.lock:
            self.last = generation
        if generation == self.trigger:
            self.reached.set()

    def request(self, stop) -> threading.Thread:
        def run():
            self.reached.wait(timeout=30)
            time.sleep(0.02)  # let the run go on a little: the request lands mid-generation
            with self.lock:  # no generation can be reported between reading and requesting
                self.at_request = self.last
                stop()

        thread = threading.Thread(target=run)
        thread.start()
        return thread


def test_callback_returning_false_stops_at_once_and_logs(tmp_path, limited, scene):
    planner = endless_planner(limited, scene)
    result = planner.plan(3, progress=lambda g, b, m: g < 7)
    assert result.generations_run == 7  # the generation whose callback said stop is the last
    check_logged(tmp_path, result, limited, scene, planner.ga)


def test_cancel_from_another_thread_stops_within_one_generation_and_logs(tmp_path, limited, scene):
    planner = endless_planner(limited, scene)
    watch = GenerationWatch(trigger=5)
    canceller = watch.request(planner.cancel)
    started = time.perf_counter()
    result = planner.plan(3, progress=watch)
    canceller.join()
    assert time.perf_counter() - started < 20, "cancel() did not stop the run"
    assert watch.at_request >= 5
    assert watch.at_request <= result.generations_run <= watch.at_request + 1, (
        watch.at_request,
        result.generations_run,
    )
    check_logged(tmp_path, result, limited, scene, planner.ga)


def test_sigint_stops_within_one_generation_with_the_partial_result(tmp_path, limited, scene):
    planner = endless_planner(limited, scene)
    watch = GenerationWatch(trigger=5)
    sender = watch.request(lambda: os.kill(os.getpid(), signal.SIGINT))
    with pytest.raises(KeyboardInterrupt) as info:
        planner.plan(3, progress=watch)
    sender.join()
    partial = info.value.partial_result
    # The signal is seen when the GIL is next taken, once per generation, before the callback.
    assert watch.at_request <= partial.generations_run <= watch.at_request + 1, (
        watch.at_request,
        partial.generations_run,
    )
    check_logged(tmp_path, partial, limited, scene, planner.ga)


def test_sigint_to_bezga_plan_exits_130_with_the_interrupted_log(tmp_path):
    run = small_run(tmp_path)  # orders 2 and 3, 60 points, population 8: made endless
    run.write_text(
        run.read_text(encoding="utf-8").replace("generations = 3", f"generations = {ENDLESS}"), encoding="utf-8"
    )
    assert str(ENDLESS) in run.read_text(encoding="utf-8")
    logs = tmp_path / "out" / "logs"
    child = subprocess.Popen(
        [sys.executable, "-m", "bezga", "plan", str(run), "--quiet"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not (logs / "straight-line.mcap").exists():  # written just before the GA starts
            assert child.poll() is None, child.communicate()
            assert time.monotonic() < deadline, "bezga plan never started its run"
            time.sleep(0.02)
        time.sleep(0.3)  # a few hundred generations in
        child.send_signal(signal.SIGINT)
        sent = time.monotonic()
        out, err = child.communicate(timeout=30)
        stopped_after = time.monotonic() - sent
    finally:
        if child.poll() is None:
            child.kill()
        child.stdout.close()  # also when the wait above timed out: no unclosed pipe for a later test's warning
        child.stderr.close()
        child.wait()
    assert child.returncode == 130, err
    assert "interrupted" in err and "order2.mcap" in err and "Traceback" not in err
    # Prompt: the log is written and the process gone within seconds, not the hours left to run.
    assert stopped_after < 10, stopped_after
    bundle = read_log_bundle(logs / "order2.mcap")
    result = bundle.result
    assert bundle.run == "interrupted" and result.interrupted
    assert 1 <= result.generations_run < ENDLESS and bundle.ga.generations == ENDLESS
    assert len(result.fitness_history) == result.generations_run
    assert result.path.shape == (60, 3) and result.order == 2
