"""Figures: each function writes a PNG that is not blank, for gaps, no obstacles and several."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

import bezga
from bezga.io.log import write_log
from bezga.viz import common, plots

ROBOT = bezga.Robot.preset("paper-limited")
A, B = (-0.1, 0.2, 0.7), (0.3, -0.1, 0.4)
BOXES = (
    bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)),
    bezga.Box((-0.1, 0.0, 0.3), (0.0, 0.1, 0.5)),
    bezga.Box((-0.2, 0.1, -0.3), (0.0, 0.5, 0.6)),
)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def bezier(control: np.ndarray, n: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n)[:, None]
    k = len(control) - 1
    return sum(math.comb(k, j) * t**j * (1 - t) ** (k - j) * control[j] for j in range(k + 1))


def result(
    seed: int = 0,
    order: int = 2,
    n: int = 150,
    generations: int = 15,
    gap: slice | None = slice(40, 55),
    interrupted: bool = False,
    boxes=(),
) -> bezga.PlanResult:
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
        order=order,
        control_points=control,
        path=path,
        fitness_history=best,
        mean_fitness_history=best * 0.6,
        best_fitness=float(best[-1]) if generations else 0.0,
        best_generation=int(np.argmax(best == best[-1]) + 1) if generations else 0,
        generations_run=generations,
        interrupted=interrupted,
        available=available,
        available8=available8,
        total_available=int(available.sum()),
        switches=1,
        gaps=int(missing.sum()),
        feasible=not missing.any(),
        route=np.array([[0, 0, n - 1]], dtype=np.int64),
        route_configuration=np.where(missing, -1, 0).astype(np.int64),
        joint_angles=joint_angles,
        min_clearance=np.array([plots.distance_to_box(path, b).min() for b in boxes]),
        near_obstacle=near,
        points_near_obstacles=int(near.sum()),
        objective="paper",
        evaluations=100,
        wall_time=0.25,
        threads=2,
        seed=seed,
    )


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
    available = {
        "random": rng.random((300, 4)) < 0.5,
        "none": np.zeros((300, 4), bool),
        "all": np.ones((300, 4), bool),
    }[fill]
    assert_png(plots.plot_availability(available, tmp_path / "fig4.png", f"Figure 4 ({fill})"))


def test_availability_rejects_a_wrong_shape(tmp_path):
    with pytest.raises(ValueError, match=r"\(n, 4\)"):
        plots.plot_availability(np.zeros((10, 8), bool), tmp_path / "x.png", "eight columns")
    assert not (tmp_path / "x.png").exists()


def test_fitness(tmp_path):
    histories = {
        "order 2": result(3, 2),
        "order 3": result(4, 3, interrupted=True, generations=6),
        "straight line": result(5, 2, generations=0),
    }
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
    points = np.array(
        [[0.5, 0.5, 0.5], [1.0, 0.5, 0.5], [1.5, 0.5, 0.5], [-0.3, -0.4, 0.5], [2.0, 2.0, 2.0], [np.nan, 0.0, 0.0]]
    )
    distance = plots.distance_to_box(points, box)
    assert distance[:5] == pytest.approx([0.0, 0.0, 0.5, 0.5, math.sqrt(3.0)])
    assert np.isnan(distance[5])


# -- what the figures say ---------------------------------------------------------------------------


@pytest.fixture
def drawn(monkeypatch):
    """The figures the plot functions save, kept open for inspection (each is still written)."""
    figures = []
    save = common.save

    def keep(fig, out):
        figures.append(fig)
        return save(fig, out)

    monkeypatch.setattr(common, "save", keep)
    return figures


def switching(seed: int = 40, n: int = 120, switch_at: int = 60) -> bezga.PlanResult:
    """A route on C1 then C2 with a 3 rad step of every joint at the switch (another configuration's angles)."""
    r = result(seed, 3, n=n, gap=None)
    configuration = np.where(np.arange(n) < switch_at, 0, 1).astype(np.int64)
    angles = np.array(r.joint_angles)
    angles[switch_at:] += 3.0
    return dataclasses.replace(
        r,
        route_configuration=configuration,
        joint_angles=angles,
        switches=1,
        route=np.array([[0, 0, switch_at - 1], [1, switch_at, n - 1]], dtype=np.int64),
    )


def infeasible(seed: int = 50, boxes=BOXES[:1]) -> bezga.PlanResult:
    """The straight line through a box, answered "infeasible" with a reason, as the roadmap does."""
    r = result(seed, 4, gap=None, boxes=boxes)
    line = np.linspace(A, B, len(r.path))
    return dataclasses.replace(
        r,
        path=line,
        control_points=np.linspace(A, B, 5),
        objective="executable",
        status="infeasible",
        reason="no-kinematic-corridor: every branch meets the box",
    )


def lines_with(ax, points: np.ndarray) -> list:
    """The 3D lines of ``ax`` that draw ``points`` (n, 3) or a part of them (the rest NaN), judged in x and y."""
    points = np.asarray(points, float)
    found = []
    for line in ax.get_lines():
        x, y, _ = (np.asarray(v, float) for v in line.get_data_3d())
        shown = np.isfinite(x) & np.isfinite(y)
        if (
            len(x) == len(points)
            and shown.any()
            and np.allclose(x[shown], points[shown, 0])
            and np.allclose(y[shown], points[shown, 1])
        ):
            found.append(line)
    return found


def test_joint_steps_break_at_a_switch_and_the_key_gives_the_tables_maxima(tmp_path, drawn):
    from bezga.report.tables import smoothness_table
    from bezga.smoothness import smoothness

    r = switching()
    plots.plot_joint_angles({"order 3": r}, tmp_path / "fig15.png")
    fig = drawn[-1]
    angle_panels, step_panels = fig.axes[0:12:2], fig.axes[1:12:2]
    for j, (angle_panel, step_panel) in enumerate(zip(angle_panels, step_panels)):
        x, theta = (np.asarray(v, float) for v in angle_panel.get_lines()[0].get_data())
        broken = np.flatnonzero(np.isnan(x))
        assert len(broken) == 1 and x[broken[0] - 1] == 59 and x[broken[0] + 1] == 60  # the line breaks at the switch
        steps = np.asarray(step_panel.get_lines()[0].get_ydata(), float)
        assert np.isnan(steps[59]) and np.isfinite(np.delete(steps, 59)).all()  # the 3 rad step is not drawn
        assert np.nanmax(np.abs(steps)) < 0.5
        key = [t.get_text() for t in step_panel.get_legend().get_texts()]
        assert key == [f"{smoothness(r).max_step[j]:.4f}"]
        assert "(rad)" in step_panel.get_legend().get_title().get_text() and "(rad)" in step_panel.get_ylabel()
    row = smoothness_table([("order 3", "paper", r)])[-1]
    assert all(f"| {t.get_text()} |" in row for ax in step_panels for t in ax.get_legend().get_texts())


def test_joint_steps_of_a_branch_end_where_it_breaks_and_pair_the_objectives(tmp_path, drawn):
    report = bezga.analyse_path(ROBOT, bezga.straight_line(A, B, 200))
    assert report.executable
    assert np.allclose(report.largest_step_per_joint, np.nanmax(np.abs(np.diff(report.joint_angles, axis=0)), axis=0))
    kept = np.where(np.arange(200)[:, None] < 150, report.joint_angles, np.nan)
    broken = dataclasses.replace(
        report,
        executable=False,
        joint_angles=kept,
        stretch=(0, 149),
        largest_step_per_joint=np.nanmax(np.abs(np.diff(kept, axis=0)), axis=0),
    )
    seed, executable = result(60, 3, n=200, gap=None), result(61, 3, n=200, gap=None)
    plots.plot_branch_joint_angles(
        {"order 3": {"seed objective": (seed, broken), "executable objective": (executable, report)}},
        tmp_path / "fig16.png",
    )
    fig = drawn[-1]
    dashed, solid = fig.axes[0].get_lines()
    assert dashed.get_color() == solid.get_color() and dashed.get_linestyle() != solid.get_linestyle()
    assert np.isnan(dashed.get_ydata()[150:]).all() and np.isfinite(solid.get_ydata()).all()
    for j in range(6):
        key = [t.get_text() for t in fig.axes[2 * j + 1].get_legend().get_texts()]
        assert key == [f"{broken.largest_step_per_joint[j]:.4f} / {report.largest_step_per_joint[j]:.4f}"]
    assert "seed / executable" in fig.axes[1].get_legend().get_title().get_text()
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["order 3", "seed objective", "executable objective"]


def test_an_infeasible_result_is_said_and_its_path_not_drawn(tmp_path, drawn):
    box = BOXES[0]
    seed, answer = result(70, 4, boxes=[box]), infeasible()
    plots.plot_avoidance(
        seed, answer, box, 0.05, tmp_path / "fig17b.png", names=("(a) seed objective", "(b) executable objective")
    )
    left, right = drawn[-1].axes
    assert "infeasible: no-kinematic-corridor" in right.get_title()
    assert not lines_with(right, answer.path) and lines_with(left, seed.path)
    assert "infeasible" not in left.get_title()

    plots.plot_path_pairs(
        {"order 4": {"seed objective": seed, "executable objective": answer}}, tmp_path / "fig17a.png", obstacles=[box]
    )
    ax = drawn[-1].axes[0]
    assert "order 4, executable objective: infeasible: no-kinematic-corridor" in ax.get_title()
    assert not lines_with(ax, answer.path) and lines_with(ax, seed.path)

    plots.plot_joint_angles({"order 4": answer, "order 3": result(71, 3)}, tmp_path / "fig15.png")
    fig = drawn[-1]
    assert len(fig.axes[0].get_lines()) == 1  # order 3's only
    assert any("order 4: infeasible: no-kinematic-corridor" in t.get_text() for t in fig.texts)


def test_a_not_found_result_is_drawn_as_the_best_path_and_said(tmp_path, drawn):
    box = BOXES[0]
    best = dataclasses.replace(
        result(72, 4, boxes=[box]),
        objective="executable",
        status="not-found",
        reason="closest approach 0.012 m to box 0, δ 0.05 m",
    )
    plots.plot_avoidance(result(73, 4, boxes=[box]), best, box, 0.05, tmp_path / "fig.png")
    right = drawn[-1].axes[1]
    assert "not found: closest approach 0.012 m" in right.get_title() and "(drawn, not executable)" in right.get_title()
    assert lines_with(right, best.path)


def test_coinciding_control_points_get_one_label(tmp_path, drawn):
    corner = (0.5517, 0.5517, 0.5517)
    order3 = np.array([A, (0.3, 0.3, 0.4), corner, B])
    order4 = np.array([A, (-0.2, 0.2, 0.2), corner, corner, B])
    labels = plots.control_point_labels([("order 3", order3), ("order 4", order4)], tolerance=0.005)
    texts = [text for _, text, _ in labels]
    assert texts == ["P1", "P2 (order 3) = P2, P3 (order 4)", "P1"]
    positions = np.array([p for p, _, _ in labels])
    assert min(np.linalg.norm(a - b) for i, a in enumerate(positions) for b in positions[i + 1 :]) > 0.005

    results = {
        name: dataclasses.replace(result(80 + k, k + 2, n=150), control_points=c, path=bezier(c, 150))
        for k, (name, c) in enumerate((("order 3", order3), ("order 4", order4)))
    }
    plots.plot_path_3d(results, tmp_path / "fig06a.png")
    ax = drawn[-1].axes[0]
    drawn_texts = [t.get_text().strip() for t in ax.texts if t.get_text().strip().startswith("P")]
    assert sorted(drawn_texts) == sorted(texts)
    assert len(lines_with(ax, results["order 3"].path)) == 1 and len(lines_with(ax, results["order 4"].path)) == 1


def test_the_z_label_reads_upright_from_every_view(tmp_path, drawn):
    r = result(90)
    plots.plot_line_3d(bezga.Survey(points=r.path, available8=r.available8, available=r.available), tmp_path / "f.png")
    for ax in drawn[-1].axes:
        label = ax.zaxis.label
        assert label.get_rotation() == 90 and not ax.zaxis.get_rotate_label(label.get_text())


def test_availability_axis_is_0_based(tmp_path, drawn):
    available = np.zeros((10, 4), bool)
    available[0, 0] = available[9, 0] = True
    plots.plot_availability(available, tmp_path / "fig4.png", "ends only")
    ax = drawn[-1].axes[0]
    bars = [p for p in ax.collections if p.get_label().startswith("C1")][0]
    starts = sorted(path.vertices[:, 0].min() for path in bars.get_paths())
    assert starts == [-0.5, 8.5]
    assert "0 = A, 9 = B" in ax.get_xlabel()


def figure_text(fig) -> str:
    """Every title, note and label text of a figure, joined."""
    parts = [fig._suptitle.get_text() if fig._suptitle else ""] + [t.get_text() for t in fig.texts]
    for ax in fig.axes:
        parts += [ax.get_title()] + [t.get_text() for t in ax.texts]
    return "\n".join(parts)


@pytest.mark.parametrize("status", ["executable", "infeasible", "not-found"])
def test_every_figure_of_a_log_says_its_results_status(tmp_path, drawn, status):
    box = BOXES[0]
    reason = f"the {status} reason"
    r = dataclasses.replace(result(95, 3, generations=8, boxes=[box]), status=status, reason=reason)
    scenario = bezga.Scenario(start=A, goal=B, points=len(r.path), obstacles=(box,))
    log = write_log(tmp_path / "run.mcap", r, robot=ROBOT, scenario=scenario, ga=bezga.GAConfig(generations=8))
    written = plots.plot_log(log, tmp_path / "figures")
    assert len(drawn) == len(written) == 5
    said = {"executable": None, "infeasible": f"infeasible: {reason}", "not-found": f"not found: {reason}"}[status]
    for fig, path in zip(drawn, written):
        text = figure_text(fig)
        assert "log run.mcap" in text.replace("\n", " ") and "run:" not in text, (
            path.name,
            text,
        )  # the file named once, as a file
        if said is None:
            assert "infeasible" not in text and "not found" not in text, path.name
        else:
            assert said in text.replace("\n", " ").replace("    ", ""), path.name
        for ax in fig.axes:
            if hasattr(ax, "get_zlim") and path.name != "run-line.png":  # the path figures
                assert bool(lines_with(ax, r.path)) == (status != "infeasible"), path.name


# -- shapes beyond boxes: drawn as the planner saw them ---------------------------------------------


def grid_mesh(n: int, corner, size: float, name: str) -> bezga.Mesh:
    """A flat square of 2 n^2 triangles: a table top of as many faces as a scanned fixture."""
    u = np.linspace(0.0, size, n + 1)
    x, y = np.meshgrid(u, u, indexing="ij")
    vertices = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)]) + np.asarray(corner, float)
    k = np.arange(n * (n + 1)).reshape(n, n + 1)[:, :n].ravel()
    triangles = np.vstack([np.column_stack([k, k + n + 1, k + 1]), np.column_stack([k + 1, k + n + 1, k + n + 2])])
    return bezga.Mesh.from_triangles(vertices, triangles, name)


def test_a_figure_of_shapes_draws_each_one(tmp_path, drawn):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Path3DCollection, Poly3DCollection

    from bezga.viz import scene3d

    table = grid_mesh(60, (-0.3, -0.3, 0.0), 0.6, "table.stl")  # 7200 triangles: drawn decimated
    fixture = grid_mesh(10, (0.2, 0.2, 0.2), 0.1, "fixture.stl")  # 200 triangles: drawn whole
    cloud = bezga.PointCloud(np.random.default_rng(5).uniform(-0.2, 0.2, (10_000, 3)) + [0.0, 0.4, 0.6], 0.01)
    sphere = bezga.Sphere((0.1, -0.2, 0.5), 0.05)
    cylinder = bezga.Cylinder(0.04, 0.3, center=(-0.3, 0.2, 0.3))
    plots.plot_path_3d({"order 2": result(3)}, tmp_path / "shapes.png", [sphere, cylinder, table, fixture, cloud])
    ax = drawn[-1].axes[0]
    faces = sorted(len(c.get_paths()) for c in ax.collections if isinstance(c, Poly3DCollection))
    assert faces[0] == 200 and scene3d.MAX_DRAWN_TRIANGLES / 4 < faces[1] <= scene3d.MAX_DRAWN_TRIANGLES, faces
    wires = [c for c in ax.collections if isinstance(c, Line3DCollection) and c.get_label() == "obstacle"]
    assert len(wires) == 1 and len(wires[0].get_segments()) == 3 + 2 + 4  # three great circles; two rims, four sides
    dots = [c for c in ax.collections if isinstance(c, Path3DCollection) and "point cloud" in c.get_label()]
    assert len(dots) == 1 and len(dots[0].get_offsets()) == len(range(0, 10_000, 3))
    labels = [c.get_label() for c in ax.collections]
    assert f"mesh: table.stl (decimated: {faces[1]:,} of 7,200 triangles)" in labels and "mesh: fixture.stl" in labels
    assert "point cloud, radius 0.01 m (3,334 of 10,000 points drawn)" in labels
    assert_png(tmp_path / "shapes.png")


def test_a_decimated_mesh_keeps_its_surface():
    from bezga.viz import scene3d

    table = grid_mesh(60, (-0.3, -0.3, 0.0), 0.6, "table.stl")
    faces = scene3d.decimated(table.vertices, table.triangles, 3000)
    assert 500 < len(faces) <= 3000
    area = 0.5 * np.linalg.norm(np.cross(faces[:, 1] - faces[:, 0], faces[:, 2] - faces[:, 0]), axis=1).sum()
    assert area == pytest.approx(0.6 * 0.6, rel=0.1)  # the whole table top, no stripes or holes
    assert np.all(faces.min(axis=(0, 1)) >= table.vertices.min(axis=0) - 1e-12)  # within the mesh's bounds
    assert np.all(faces.max(axis=(0, 1)) <= table.vertices.max(axis=0) + 1e-12)


def test_a_mesh_file_is_named_by_its_file_not_its_folders(tmp_path, drawn):
    folder = tmp_path / "cell" / "fixtures"
    folder.mkdir(parents=True)
    stl = folder / "clamp.stl"
    stl.write_text(
        "solid clamp\n facet normal 0 0 1\n  outer loop\n   vertex 0.3 0.3 0.2\n   vertex 0.4 0.3 0.2\n"
        "   vertex 0.3 0.4 0.2\n  endloop\n endfacet\nendsolid clamp\n"
    )
    plots.plot_path_3d({"order 2": result(3)}, tmp_path / "file.png", [bezga.Mesh(stl)])
    labels = [c.get_label() for c in drawn[-1].axes[0].collections]
    assert "mesh: clamp.stl" in labels, labels


def test_the_path_is_red_where_it_comes_within_delta_of_a_shape(tmp_path, drawn):
    r = result(4, 2)
    path = np.asarray(r.path)
    centre, radius, delta = path[len(path) // 2] + [0.0, 0.0, 0.06], 0.03, 0.05
    sphere = bezga.Sphere(tuple(centre), radius)
    near = int((np.linalg.norm(path - centre, axis=1) - radius <= delta).sum())  # the sphere's closed form, here
    assert 0 < near < len(path)
    plots.plot_avoidance(r, r, sphere, delta, tmp_path / "near.png")
    ax = drawn[-1].axes[0]
    labels = [line.get_label() for line in ax.lines]
    assert f"within δ = 0.05 m of an obstacle ({near} points)" in labels, labels
    least = float((np.linalg.norm(path - centre, axis=1) - radius).min())
    assert f"min distance: {least:.3f} (sphere 0) m" in figure_text(drawn[-1])


def test_a_box_only_figure_keeps_its_words(tmp_path, drawn):
    r = result(4, 2, boxes=BOXES[:1])
    plots.plot_avoidance(r, r, BOXES[0], 0.05, tmp_path / "box.png")
    ax = drawn[-1].axes[0]
    assert any(line.get_label().startswith("within δ = 0.05 m of a box (") for line in ax.lines)
    assert "min distance to box: " in figure_text(drawn[-1])
