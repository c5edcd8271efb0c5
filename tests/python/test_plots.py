"""Figures: each function writes a PNG that is not blank, for gaps, no obstacles and several."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

import bezga
from bezga import plots
from bezga.log import write_log

ROBOT = bezga.Robot.preset("paper-limited")
A, B = (-0.1, 0.2, 0.7), (0.3, -0.1, 0.4)
BOXES = (bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)), bezga.Box((-0.1, 0.0, 0.3), (0.0, 0.1, 0.5)),
         bezga.Box((-0.2, 0.1, -0.3), (0.0, 0.5, 0.6)))
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def bezier(control: np.ndarray, n: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n)[:, None]
    k = len(control) - 1
    return sum(math.comb(k, j) * t**j * (1 - t) ** (k - j) * control[j] for j in range(k + 1))


def result(seed: int = 0, order: int = 2, n: int = 150, generations: int = 15, gap: slice | None = slice(40, 55),
           interrupted: bool = False, boxes=()) -> bezga.PlanResult:
    """A smooth Bézier path from A to B with made-up availability, joint angles (NaN in the gap) and history."""
    rng = np.random.default_rng(seed)
    control = np.vstack([A, *rng.uniform(-0.5517, 0.5517, (order - 1, 3)), B])
    path = bezier(control, n)
    available8 = rng.random((n, 8)) < 0.7
    available8[:, 0:2] = True  # C1 throughout, as in the seed's Figures 6b-8b ...
    if gap is not None:
        available8[gap] = False  # ... except in the gap
    available = bezga.Robot.arm_configurations(available8)
    missing = ~available.any(axis=1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    joint_angles = np.sin(3 * t + np.arange(6) + seed) * 2.5
    joint_angles[missing] = np.nan
    best = np.maximum.accumulate(300 + 500 * rng.random(generations))
    near = np.zeros(n, bool)
    for box in boxes:
        near |= plots.distance_to_box(path, box) <= 0.05
    return bezga.PlanResult(
        order=order, control_points=control, path=path, fitness_history=best, mean_fitness_history=best * 0.6,
        best_fitness=float(best[-1]) if generations else 0.0,
        best_generation=int(np.argmax(best == best[-1]) + 1) if generations else 0, generations_run=generations,
        interrupted=interrupted, available=available, available8=available8, total_available=int(available.sum()),
        switches=1, gaps=int(missing.sum()), feasible=not missing.any(),
        route=np.array([[0, 0, n - 1]], dtype=np.int64),
        route_configuration=np.where(missing, -1, 0).astype(np.int64), joint_angles=joint_angles,
        min_clearance=np.array([plots.distance_to_box(path, b).min() for b in boxes]), near_obstacle=near,
        points_near_obstacles=int(near.sum()), objective="paper", evaluations=100, wall_time=0.25, threads=2, seed=seed)


def assert_png(path: Path) -> None:
    path = Path(path)
    assert path.is_file() and path.stat().st_size > 0
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    pixels = imread(path)[..., :3]
    assert pixels.std() > 0.02, f"{path.name} looks blank"


def test_line_3d_from_a_real_survey(tmp_path):
    survey = bezga.survey(ROBOT, bezga.straight_line(A, B, 200))
    out = plots.plot_line_3d(survey, tmp_path / "fig3.png", "Figure 3: straight line A to B")
    assert out == tmp_path / "fig3.png"
    assert_png(out)


def test_line_3d_with_points_that_have_no_configuration(tmp_path):
    r = result(1)
    survey = bezga.Survey(points=r.path, available8=r.available8, available=r.available)
    assert_png(plots.plot_line_3d(survey, tmp_path / "sub" / "fig3.png", "with a gap"))  # creates the folder


@pytest.mark.parametrize("fill", ["random", "none", "all"])
def test_availability(tmp_path, fill):
    rng = np.random.default_rng(2)
    available = {"random": rng.random((300, 4)) < 0.5, "none": np.zeros((300, 4), bool),
                 "all": np.ones((300, 4), bool)}[fill]
    assert_png(plots.plot_availability(available, tmp_path / "fig4.png", f"Figure 4 ({fill})"))


def test_availability_rejects_a_wrong_shape(tmp_path):
    with pytest.raises(ValueError, match=r"\(n, 4\)"):
        plots.plot_availability(np.zeros((10, 8), bool), tmp_path / "x.png", "eight columns")
    assert not (tmp_path / "x.png").exists()


def test_fitness(tmp_path):
    histories = {"order 2": result(3, 2), "order 3": result(4, 3, interrupted=True, generations=6),
                 "straight line": result(5, 2, generations=0)}
    assert_png(plots.plot_fitness(histories, tmp_path / "fig5.png"))


@pytest.mark.parametrize("boxes", [0, 3])
def test_path_3d(tmp_path, boxes):
    results = {f"order {k}": result(10 + k, k, boxes=BOXES[:boxes]) for k in (2, 3, 4)}
    assert_png(plots.plot_path_3d(results, tmp_path / "fig6a.png", obstacles=BOXES[:boxes], safe_distance=0.05))


def test_avoidance(tmp_path):
    box = BOXES[0]
    before, after = result(20, 3, boxes=[box]), result(21, 3, boxes=[box])
    before.path[60:70] = (0.3, 0.4, 0.45)  # inside the box: a red stretch for certain
    assert_png(plots.plot_avoidance(before, after, box, 0.05, tmp_path / "fig9.png"))


def test_fitness_and_availability(tmp_path):
    assert_png(plots.plot_fitness_and_availability(result(22, 4), tmp_path / "fig10.png", "Figure 10"))


def test_joint_angles_with_gaps_and_an_all_gap_path(tmp_path):
    all_gap = result(24, 2, gap=slice(None))
    assert np.isnan(all_gap.joint_angles).all()
    results = {"order 2": result(23, 2), "order 3": result(25, 3, gap=None), "no configuration": all_gap}
    assert_png(plots.plot_joint_angles(results, tmp_path / "fig15.png"))


@pytest.mark.parametrize("boxes, generations", [(3, 12), (0, 0)])
def test_plot_log_draws_from_the_log_alone(tmp_path, boxes, generations):
    r = result(30, 3, generations=generations, boxes=BOXES[:boxes])
    scenario = bezga.Scenario(start=A, goal=B, points=len(r.path), obstacles=BOXES[:boxes])
    log = write_log(tmp_path / "run.mcap", r, robot=ROBOT, scenario=scenario, ga=bezga.GAConfig(generations=12))
    written = plots.plot_log(log, tmp_path / "figures")
    names = {p.name for p in written}
    assert {"run-line.png", "run-path.png", "run-joints.png"} <= names
    assert ("run-fitness-availability.png" in names) == (generations > 0)
    assert ("run-availability.png" in names) == (generations == 0)
    assert ("run-obstacles.png" in names) == (boxes > 0)
    for path in written:
        assert path.parent == tmp_path / "figures"
        assert_png(path)


def test_distance_to_box_closed_form():
    box = bezga.Box((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    points = np.array([[0.5, 0.5, 0.5], [1.0, 0.5, 0.5], [1.5, 0.5, 0.5], [-0.3, -0.4, 0.5], [2.0, 2.0, 2.0],
                       [np.nan, 0.0, 0.0]])
    distance = plots.distance_to_box(points, box)
    assert distance[:5] == pytest.approx([0.0, 0.0, 0.5, 0.5, math.sqrt(3.0)])
    assert np.isnan(distance[5])
