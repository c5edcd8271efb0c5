"""The workspace roadmap and the executable objective's answer, judged by the independent analysis."""

import numpy as np
import pytest
from conftest import SEED_A, SEED_B

import bezga
from bezga.roadmap import counterexample

ORDER4_BOX = bezga.Box((-0.1, 0.0, 0.3), (0.4, 0.4, 0.5))  # the seed's order-4 obstacle case; overlaps the base column
SIDE_BOX = bezga.Box((0.12, 0.0, 0.52), (0.2, 0.1, 0.58))  # across the straight line, off the base column


def tool_clearance(path, boxes):
    """The tool point's smallest distance to the boxes (closed form, here)."""
    best = np.inf
    for b in boxes:
        gap = np.maximum(np.maximum(np.asarray(b.min) - path, path - np.asarray(b.max)), 0.0)
        best = min(best, float(np.linalg.norm(gap, axis=1).min()))
    return best


def test_roadmap_answers_the_seed_line_case(limited):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B)
    answer = bezga.roadmap(limited, scene)
    assert answer.solvable and answer.code == "solvable" and answer.branch >= 0
    assert (
        answer.path.shape[1] == 3 and np.array_equal(answer.path[0], SEED_A) and np.array_equal(answer.path[-1], SEED_B)
    )
    assert answer.time > 0
    assert answer.freedom.shape == (0, 3)  # a fixed orientation: no freedom to report
    # The polyline, resampled by arc length, passes the analysis.
    length = np.r_[0, np.cumsum(np.linalg.norm(np.diff(answer.path, axis=0), axis=1))]
    s = np.linspace(0, length[-1], 1000)
    points = np.column_stack([np.interp(s, length, answer.path[:, k]) for k in range(3)])
    assert bezga.analyse_path(limited, points).executable


def test_roadmap_rejects_bad_input(limited):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B)
    with pytest.raises(ValueError, match="resolution"):
        bezga.roadmap(limited, scene, resolution=-1)
    with pytest.raises(TypeError, match="scene"):
        bezga.roadmap(limited, "scene")
    with pytest.raises(ValueError, match="free_axis_rotation"):  # a changing orientation and part of a turn
        bezga.roadmap(
            limited,
            bezga.Scenario(start=SEED_A, goal=SEED_B, goal_rpy=(0.2, 0, 0), free_axis_rotation=(-1.0, 1.0)),
        )


@pytest.mark.parametrize("threads", [1, 2, 4])
def test_plan_on_a_solvable_query_is_executable_and_clear(limited, threads):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[SIDE_BOX])
    answer = bezga.roadmap(limited, scene)
    assert answer.solvable and answer.clear
    ga = bezga.GAConfig(objective="executable", population=40, generations=60, threads=threads)
    result = bezga.Planner(limited, scene, ga).plan(order=5)
    assert result.status == "executable", result.reason
    report = result.analyse(limited, scene)
    assert report.executable
    assert tool_clearance(result.path, scene.obstacles) >= scene.safe_distance
    assert report.arm_clearance >= scene.safe_distance  # no static link is near this box
    if threads == 1:
        test_plan_on_a_solvable_query_is_executable_and_clear.first = result
    else:  # the same answer whatever the thread count
        first = test_plan_on_a_solvable_query_is_executable_and_clear.first
        assert np.array_equal(first.control_points, result.control_points)
        assert first.best_fitness == result.best_fitness and first.status == result.status


def test_order4_seed_case_is_infeasible_with_links_in_the_box_at_a(limited):
    # paper-limited and the order-4 box: links 2, 3 and 4 overlap the box at A on every valid branch, so
    # no path keeps the arm the safe distance from it (the base column, which no joint moves, is only warned about).
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[ORDER4_BOX])
    result = bezga.Planner(limited, scene, bezga.GAConfig(objective="executable", population=60, generations=100)).plan(
        order=4
    )
    assert result.status == "infeasible" and result.verdict_code == "start-in-collision", result.reason
    assert len(result.warnings) == 1 and "base column" in result.warnings[0]
    assert "is in collision on every valid branch" in result.reason and "penetrates box 0" in result.reason
    assert start_clearances(limited, scene).max() < scene.safe_distance  # what the reason says, checked from the IK
    assert counterexample(limited, scene) is None
    with pytest.raises(ValueError, match="infeasible"):
        result.trajectory(limited)


def start_clearances(robot, scene):
    """The whole-arm clearance of every valid IK branch at A."""
    q, valid = robot.ik(
        np.block(
            [[bezga.rotation_from_rpy(scene.rpy), np.array(scene.start)[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]]
        )
    )
    return robot.arm_clearance(q[valid], scene.obstacles)


def test_plan_on_an_infeasible_query_answers_at_once(limited):
    # A box around B: the goal is in collision on every branch, so no GA runs.
    half = np.array([0.06, 0.06, 0.06])
    scene = bezga.Scenario(
        start=SEED_A, goal=SEED_B, obstacles=[bezga.Box(np.subtract(SEED_B, half), np.add(SEED_B, half))]
    )
    result = bezga.Planner(limited, scene, bezga.GAConfig(objective="executable")).plan(order=3)
    assert result.status == "infeasible" and result.verdict_code == "goal-in-collision"
    assert "goal" in result.reason and "box 0" in result.reason
    assert result.generations_run == 0 and result.evaluations == 0
    assert counterexample(limited, scene) is None  # neither the straight line nor the GA finds a way


def test_seed_objective_gets_the_status_of_its_path_but_no_roadmap(limited):
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, points=100)
    result = bezga.Planner(limited, scene, bezga.GAConfig(population=10, generations=3)).plan(order=3)
    assert result.status in ("executable", "not-found") and result.reason
    assert result.verdict_code == "" and result.warnings == ()


def resampled(polyline, count=1000):
    length = np.r_[0, np.cumsum(np.linalg.norm(np.diff(polyline, axis=0), axis=1))]
    s = np.linspace(0, length[-1], count)
    return np.column_stack([np.interp(s, length, polyline[:, k]) for k in range(3)])


def test_a_query_without_boxes_is_never_called_cut_by_obstacles(limited):
    # Around the base from +y to -y at the tool pointing up: the search's first paths pass the wrist
    # singularity too fast; the verdict was once "obstacles-cut" (with no boxes at all). The repair
    # (removed edges stay removed, a wider cut after ten refusals) now finds a checked path.
    scene = bezga.Scenario(start=(0.257, 0.306, 0.2), goal=(0.257, -0.306, 0.2))
    answer = bezga.roadmap(limited, scene)
    assert answer.code == "solvable", answer.reason
    assert bezga.analyse_path(limited, resampled(answer.path)).executable


def test_an_unproved_query_is_unresolved_and_the_planner_never_calls_it_infeasible(limited):
    # Query 80 of bench/compare/queries-paper-limited.json: two boxes. Every path the roadmap's
    # search finds touches a box between nodes or steps too fast next to the wrist singularity,
    # and no passage made straight through the singularity passes either: nothing is proved, so
    # it must not say "infeasible".
    scene = bezga.Scenario(
        start=(0.322, -0.116, 0.127),
        goal=(0.139, 0.13, 0.189),
        obstacles=[
            bezga.Box((0.272, 0.02, 0.05), (0.402, 0.126, 0.234)),
            bezga.Box((0.174, 0.037, 0.264), (0.359, 0.14, 0.399)),
        ],
    )
    answer = bezga.roadmap(limited, scene)
    assert not answer.solvable and answer.code == "unresolved"
    assert "nothing is proved either way" in answer.reason
    assert answer.path.shape[0] >= 2 and np.array_equal(answer.path[0], scene.start)  # the last refused path
    assert answer.joints.shape == (answer.path.shape[0], 6)
    np.testing.assert_allclose(
        limited.fk(answer.joints)[:, :3, 3], answer.path, atol=1e-6
    )  # its angles reach its points
    result = bezga.Planner(limited, scene, bezga.GAConfig(objective="executable", population=20, generations=5)).plan(
        order=3
    )
    assert result.status in ("executable", "not-found")
    assert result.verdict_code == "unresolved" and "the roadmap could not decide" in result.reason
    assert result.generations_run > 0  # the GA ran, from the roadmap's last path


CONFIGURATIONS = ("front-up", "front-down", "back-up", "back-down")


def test_links_within_the_safe_distance_at_a_on_every_branch_make_it_infeasible(limited):
    # A box 0.08 m from A along -x: no branch at A touches it, but on every valid branch links 4 and 5 come
    # within the safe distance of it, so no path keeps the arm clear from its first point on.
    box = bezga.Box((-0.23, 0.15, 0.65), (-0.13, 0.25, 0.75))
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[box])
    answer = bezga.roadmap(limited, scene)
    assert answer.code == "start-in-collision", answer.reason
    assert answer.reason.startswith(
        "at the start (-0.1, 0.2, 0.7) on every valid IK branch link 4 is within the safe distance 0.05 m"
    )
    assert "link 5 is within the safe distance" in answer.reason
    clearances = start_clearances(limited, scene)
    assert 0 < clearances.max() < scene.safe_distance  # clear of the box, but not by delta, on every branch
    assert counterexample(limited, scene, clearance=scene.safe_distance) is None
    result = bezga.Planner(limited, scene, bezga.GAConfig(objective="executable")).plan(order=3)
    assert result.status == "infeasible" and result.reason == answer.reason


def warned_links(warnings):
    return [w.split(" link ")[1].split()[0] for w in warnings]


def test_each_link_is_warned_about_once(limited):
    answer = bezga.roadmap(limited, bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[ORDER4_BOX]))
    links = warned_links(answer.warnings)
    assert links and len(links) == len(set(links)), answer.warnings


def test_corridor_claim_agrees_with_the_warnings_and_the_analysis(limited):
    # A box beside the base column: the column, which no joint moves, is within the safe distance, left out of
    # the clearance and warned about once; the claim is about the moving links and the tool, as measured.
    box = bezga.Box((-0.3, -0.1, 0.0), (-0.1, 0.1, 0.15))
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[box])
    answer = bezga.roadmap(limited, scene)
    assert answer.solvable and answer.clear, answer.reason
    assert warned_links(answer.warnings) == ["1"] and "which no joint moves" in answer.warnings[0], answer.warnings
    assert "keeps the tool and the moving links at least 0.05 m" in answer.reason
    assert f"smallest clearance {answer.clearance:.3f} m" in answer.reason
    report = bezga.analyse_path(limited, resampled(answer.path), obstacles=scene.obstacles)
    assert report.executable
    assert report.arm_clearance < scene.safe_distance  # the whole arm, the base column included: what the warning says
    result = bezga.Planner(limited, scene, bezga.GAConfig(objective="executable")).plan(order=3)
    assert result.status == "executable", result.reason
    assert result.clearance >= scene.safe_distance  # the moving links and the tool


BESIDE_THE_COLUMN = bezga.Box((-0.3, -0.1, 0.0), (-0.1, 0.1, 0.15))  # within the safe distance of the base column only


def box_as_mesh(box: bezga.Box, name: str) -> bezga.Mesh:
    lo, hi = np.asarray(box.min), np.asarray(box.max)
    corners = np.array(
        [[hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]] for i in range(8)]
    )
    faces = [[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4]]
    faces += [[2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]]
    return bezga.Mesh.from_triangles(corners, faces, name)


@pytest.mark.parametrize(
    "shape, name",
    [
        (box_as_mesh(BESIDE_THE_COLUMN, "table"), "mesh 0 ('table')"),
        (bezga.Cylinder(0.1, 0.15, center=(-0.2, 0.0, 0.075)), "cylinder 0"),
    ],
)
def test_a_shape_beside_the_base_column_is_pinned_and_warned_about_as_a_box_is(limited, shape, name):
    # Before, only boxes pinned the column: its clearance to the shape refused every branch at A and the
    # query was answered "infeasible" (start-in-collision, "link 1 (the base column) penetrates shape 0").
    as_box = bezga.roadmap(limited, bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[BESIDE_THE_COLUMN]))
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[shape])
    answer = bezga.roadmap(limited, scene)
    assert answer.solvable, answer.reason
    assert warned_links(answer.warnings) == warned_links(as_box.warnings) == ["1"], answer.warnings
    assert answer.warnings[0].startswith(f"{name} is within the safe distance of link 1 (the base column)")
    assert "every obstacle" in answer.reason and "(no boxes)" not in answer.reason
    result = bezga.Planner(limited, scene, bezga.GAConfig(objective="executable")).plan(order=3)
    assert result.status == "executable", result.reason
    assert list(result.warnings) == list(answer.warnings)
    assert result.clearance >= scene.safe_distance  # the moving links and the tool, as the warning says
    column = bezga.analyse_path(limited, result.path, obstacles=scene.obstacles)
    assert column.arm_clearance < scene.safe_distance  # the whole arm, the column included: what the warning says


def test_reasons_name_a_shape_as_the_status_does(limited):
    half = np.full(3, 0.06)
    torus = box_as_mesh(bezga.Box(np.subtract(SEED_A, half), np.add(SEED_A, half)), "torus")
    far = bezga.Box((0.6, 0.6, 0.0), (0.7, 0.7, 0.1))
    scene = bezga.Scenario(start=SEED_A, goal=SEED_B, obstacles=[bezga.Sphere((0.7, -0.6, 0.05), 0.05), torus, far])
    answer = bezga.roadmap(limited, scene)
    assert answer.code == "start-in-collision", answer.reason
    assert "mesh 1 ('torus')" in answer.reason and "shape " not in answer.reason
    result = bezga.Planner(limited, scene, bezga.GAConfig(objective="executable", generations=5)).plan(order=3)
    assert result.status == "infeasible" and "mesh 1 ('torus')" in result.reason, result.reason


def test_default_step_is_3cm_for_the_paper_arms_and_grows_with_a_large_arms_reach(limited):
    from bezga.roadmap import DEFAULT_RESOLUTION, default_resolution

    for name in ("paper", "paper-limited", "kuka-kr6-r700-sixx"):
        assert default_resolution(bezga.Robot.preset(name)) == DEFAULT_RESOLUTION == 0.03
    # The IRB 4600's wrist centre reaches a1 + c2 + |(c3, a2)| from joint 1's axis; 3 cm up to 0.75 m.
    reach = 0.175 + 0.900 + np.hypot(0.960, 0.175)
    irb4600 = bezga.Robot.preset("abb-irb4600")
    assert default_resolution(irb4600) == pytest.approx(0.03 * reach / 0.75, abs=1e-12)
    scene = bezga.Scenario(start=(1.2, -0.2, 0.6), goal=(1.2, 0.2, 0.6), rpy=(np.pi, 0.0, 0.0))
    assert bezga.roadmap(irb4600, scene).resolution == default_resolution(irb4600)
    assert bezga.roadmap(limited, bezga.Scenario(start=SEED_A, goal=SEED_B)).resolution == 0.03
    with pytest.raises(TypeError, match="robot"):
        default_resolution("abb-irb4600")


def test_a_query_fills_the_grid_blocks_it_reads_and_the_next_reuses_them():
    robot = bezga.Robot.preset("abb-irb4600")
    scene = bezga.Scenario(start=(1.2, -0.2, 0.6), goal=(1.2, 0.2, 0.6), rpy=(np.pi, 0.0, 0.0))
    first = bezga.roadmap(robot, scene, 0.03, cache=False)  # 2.4 million lattice points
    assert first.solvable, first.reason
    assert first.grid_points > 2_000_000
    assert 0 < first.blocks_filled * 5 < first.grid_blocks  # a short path reads a small part of the lattice
    assert first.grid_bytes > 0
    cached = bezga.roadmap(robot, scene, 0.03)
    again = bezga.roadmap(robot, scene, 0.03)
    assert again.cached and again.blocks_filled == 0 and again.build_time == 0
    assert again.code == cached.code == first.code and np.array_equal(again.path, first.path)
