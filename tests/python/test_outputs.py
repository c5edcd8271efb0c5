"""What the user reads: every output says the result's own status, reason and warnings.

The CLI's line per run, summary.md, ``bezga show``, the batch table and the MCAP ``/result`` are
each read back and compared with ``result.status``; a run whose status is not executable gets no
trajectory file. docs/outputs.md describes the outputs these tests read.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import textwrap
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader

import bezga
from bezga import batch
from bezga.batch.plan import BatchSettings, plan_query
from bezga.batch.queries import Query
from bezga.cli import main
from bezga.commands.plan_summary import plan_summary, run_lines
from bezga.io.log import read_log_bundle, summarise_log, write_log

STATUSES = ("executable", "infeasible", "not-found")

# A case where the seed's objective finds a path the arm cannot execute: preset `paper`, Table 5's order-4 box, the executable objective. The roadmap
# proves it infeasible (no GA run), so the case is fast.
ORDER4_BOX = """
    orders = [4]
    output = "out"
    [robot]
    preset = "paper"
    [scenario]
    points = {points}
    [[scenario.obstacles]]
    min = [-0.1, 0.0, 0.3]
    max = [0.4, 0.4, 0.5]
    [ga]
    population = 8
    generations = 3
    objective = "executable"
    """


def run_file(tmp_path: Path, text: str, name: str = "run.toml", **values) -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).format(**values), encoding="utf-8")
    return path


def line_for(stdout: str, label: str) -> str:
    lines = [line for line in stdout.splitlines() if line.startswith(f"{label}: ")]
    assert len(lines) == 1, stdout  # once, not twice
    return lines[0]


def status_in_line(line: str) -> str:
    """The status word a `bezga plan` line starts with, after its label."""
    return line.partition(": ")[2].split(";")[0].split(":")[0].split(" (")[0]


def summary_status(text: str, label: str) -> str:
    """The status a summary.md's *Status* list gives ``label``."""
    for line in text.splitlines():
        if line.startswith(f"- {label}: **"):
            return line.split("**")[1]
    raise AssertionError(f"no status for {label} in summary.md")


def shown_status(text: str) -> str:
    line = next(line for line in text.splitlines() if line.startswith("status "))
    return line.removeprefix("status").strip().split(":")[0]


# -- the infeasible order-4 case, in every output ----------------------------------------------------


@pytest.fixture(scope="module")
def order4_box(tmp_path_factory):
    folder = tmp_path_factory.mktemp("order4")
    path = run_file(folder, ORDER4_BOX, points=200)
    config = bezga.io.config.load_config(path)
    result = bezga.Planner(config.robot, config.scenario, config.ga).plan(4)
    return folder, path, config, result


def test_the_order4_box_case_is_infeasible(order4_box):
    *_, result = order4_box
    assert result.status == "infeasible" and result.reason


def test_plan_line_summary_and_show_say_infeasible_and_write_no_trajectory(order4_box, capsys, monkeypatch):
    folder, path, _, result = order4_box
    monkeypatch.chdir(folder)
    assert main(["plan", str(path)]) == 0
    out = capsys.readouterr().out
    line = line_for(out, "order 4")
    assert line.startswith(f"order 4: infeasible: {result.reason.removeprefix('infeasible: ')}"), line
    assert "no trajectory file" in line and "executable, trajectory" not in line
    assert not list((folder / "out").rglob("order4-trajectory.*"))
    text = (folder / "out" / "summary.md").read_text(encoding="utf-8")
    assert summary_status(text, "order 4") == "infeasible"
    assert f"**infeasible**: {result.reason.removeprefix('infeasible: ')}" in text
    assert "| 4 | infeasible |" in text  # the orders table's status column
    shown = summarise_log(folder / "out" / "logs" / "order4.mcap")
    assert shown_status(shown) == "infeasible" and result.reason in shown
    for warning in result.warnings:
        assert f"warning      {warning}" in shown and f"  warning: {warning}" in out
    assert "run          complete" in shown and "status       complete" not in shown
    assert read_log_bundle(folder / "out" / "logs" / "order4.mcap").result.status == "infeasible"


def test_batch_row_says_infeasible_with_its_reason(order4_box, tmp_path):
    _, path, config, result = order4_box
    queries = tmp_path / "q.csv"
    queries.write_text('id,start,goal,order\nbox,"[-0.1, 0.2, 0.7]","[0.3, -0.1, 0.4]",4\n', encoding="utf-8")
    batch.run_batch(queries, path, tmp_path / "out", engine="inprocess")
    (row,) = pq.read_table(tmp_path / "out" / batch.RESULTS).to_pylist()
    assert (row["status"], row["reason"], row["success"]) == ("infeasible", result.reason, False)


def test_the_result_message_holds_status_reason_and_warnings(order4_box, tmp_path):
    _, _, config, result = order4_box
    path = write_log(tmp_path / "r.mcap", result, robot=config.robot, scenario=config.scenario, ga=config.ga)
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        ((_, _, message),) = reader.iter_messages(topics=["/result"])
    logged = json.loads(message.data)
    assert (logged["status"], logged["reason"], logged["warnings"]) == (
        "infeasible",
        result.reason,
        list(result.warnings),
    )
    assert logged["run"] == "complete" and metadata["bezga"]["status"] == "infeasible"
    assert "/trajectory" not in {c.topic for c in reader.get_summary().channels.values()}


# -- never "executable" unless the status says so ----------------------------------------------------


def labels(result, robot, scenario, ga, tmp_path: Path) -> dict[str, str]:
    """The status each output gives ``result``: the CLI line, summary.md, bezga show, the batch row."""
    config = bezga.io.config.RunConfig(robot=robot, scenario=scenario, ga=ga, orders=(result.order,))
    line = run_lines(f"order {result.order}", result)[0]
    summary = plan_summary(config, result, {result.order: result})
    log = write_log(tmp_path / "l.mcap", result, robot=robot, scenario=scenario, ga=ga)
    row = plan_query(
        BatchSettings(robot=robot, scenario=scenario, ga=ga, order=result.order),
        Query(index=0, id="q", cells={"start": list(scenario.start), "goal": list(scenario.goal)}),
    )
    return {
        "line": status_in_line(line),
        "summary": summary_status(summary, f"order {result.order}"),
        "show": shown_status(summarise_log(log)),
        "batch": row["status"],
    }


@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**16), objective=st.sampled_from(["paper", "executable"]), boxed=st.booleans())
def test_every_output_labels_a_random_scene_with_its_status(tmp_path_factory, seed, objective, boxed):
    rng = np.random.default_rng(seed)
    robot = bezga.Robot.preset("paper-limited")
    start, goal = rng.uniform((-0.4, -0.4, 0.3), (0.4, 0.4, 0.7), (2, 3))
    box = bezga.Box(min=tuple((start + goal) / 2 - 0.05), max=tuple((start + goal) / 2 + 0.05))
    scenario = bezga.Scenario(start=tuple(start), goal=tuple(goal), points=40, obstacles=(box,) if boxed else ())
    ga = bezga.GAConfig(population=6, generations=2, seed=seed, objective=objective, threads=1)
    try:
        result = bezga.Planner(robot, scenario, ga).plan(3)
    except ValueError:  # an end out of reach: not a scene
        return
    assert result.status in STATUSES
    found = labels(result, robot, scenario, ga, tmp_path_factory.mktemp("scene"))
    assert set(found.values()) == {result.status}, found


UNSAFE_SCENES = {  # abb-irb2400 straight lines on one IK branch that a controller must not run
    "arm in the box": dict(
        start=(0.931, -0.14, 1.197),
        goal=(1.187, 0.223, 0.885),
        rpy=(0.0, math.pi / 2, 0.0),
        obstacles=(bezga.Box(min=(0.909, -0.108, 0.591), max=(1.209, 0.192, 0.791)),),
    ),
    "singular wrist": dict(start=(0.6, 0.0, 0.3), goal=(0.9, 0.0, 0.3), rpy=(math.pi, 0.0, 0.0)),  # tool down
}


@pytest.mark.parametrize("scene", ["arm in the box", "singular wrist"])
def test_an_arm_in_a_box_or_a_singular_wrist_is_never_labelled_executable(tmp_path, scene):
    """Two abb-irb2400 cases that look executable to the tool-point checks: the straight line followable on one branch with the arm inside
    the box (the tool outside it), and one crossing a wrist singularity."""
    robot = bezga.Robot.preset("abb-irb2400")
    scenario = bezga.Scenario(points=120, **UNSAFE_SCENES[scene])
    ga = bezga.GAConfig(population=8, generations=3, threads=1)
    result = bezga.Planner(robot, scenario, ga).straight_line()
    report = result.analyse(robot, scenario)
    assert report.executable  # one branch from A to B: only the box or the wrist makes it unsafe
    assert (
        report.arm_clearance < 0 <= report.tool_clearance - scenario.safe_distance
        if scene == "arm in the box"
        else report.crosses_wrist_singularity
    )
    found = labels(result, robot, scenario, ga, tmp_path)
    assert set(found.values()) == {result.status}, found
    assert result.status != "executable", (report.arm_clearance, report.wrist_margin)


# -- bezga plan: options, console, wording ------------------------------------------------------------


SMALL = """
    orders = [2, 3]
    output = "out"
    [robot]
    preset = "paper-limited"
    [scenario]
    points = 60
    [ga]
    population = 8
    generations = 3
    """


def test_plan_options_replace_the_files_keys(tmp_path, capsys):
    path = run_file(tmp_path, SMALL)
    assert (
        main(
            [
                "plan",
                str(path),
                "--quiet",
                "--order",
                "4",
                "--seed",
                "7",
                "--points",
                "50",
                "--objective",
                "executable",
                "--out",
                str(tmp_path / "o"),
            ]
        )
        == 0
    )
    bundle = read_log_bundle(tmp_path / "o" / "logs" / "order4.mcap")
    assert (bundle.ga.seed, bundle.ga.objective, bundle.scenario.points) == (7, "executable", 50)
    assert not (tmp_path / "o" / "logs" / "order2.mcap").exists()
    assert main(["plan", str(path), "--quiet", "--quick", "--order", "2", "--out", str(tmp_path / "q")]) == 0
    bundle = read_log_bundle(tmp_path / "q" / "logs" / "order2.mcap")
    assert (bundle.ga.population, bundle.ga.generations, bundle.scenario.points) == (12, 6, 120)


@pytest.mark.parametrize(
    "options, expected",
    [
        (["--seed", "-1"], "bezga: error: --seed: "),
        (["--seed", "abc"], "bezga: error: --seed: "),
        (["--order", "11"], "bezga: error: --order: a Bézier order must be in [2, 10], got 11"),
        (["--points", "1"], "bezga: error: --points: "),
        (["--objective", "fast"], "bezga: error: --objective: "),
    ],
)
def test_plan_options_are_checked_like_the_file(tmp_path, capsys, options, expected):
    path = run_file(tmp_path, SMALL)
    assert main(["plan", str(path), "--quiet", *options]) == 2
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err and "run.toml: --" not in err, err
    assert not (tmp_path / "out").exists()


def test_the_same_bad_value_in_the_file_is_worded_the_same(tmp_path, capsys):
    path = run_file(tmp_path, SMALL.replace("orders = [2, 3]", "orders = [11]"))
    assert main(["plan", str(path)]) == 2
    by_file = capsys.readouterr().err
    assert main(["plan", str(run_file(tmp_path, SMALL, "b.toml")), "--order", "11"]) == 2
    by_option = capsys.readouterr().err
    assert by_file.partition("orders[0]: ")[2] == by_option.partition("--order: ")[2] != ""


def test_plan_without_a_terminal_prints_each_line_once_and_no_bars(tmp_path, capsys):
    path = run_file(tmp_path, SMALL)
    assert main(["plan", str(path), "--out", str(tmp_path / "o")]) == 0
    captured = capsys.readouterr()
    for label in ("straight line", "order 2", "order 3"):
        line_for(captured.out, label)
        assert f"{label}: " not in captured.err
    assert "━" not in captured.err and "…" not in captured.err  # no progress bar drawn into a pipe
    progress = captured.err.splitlines()
    assert len(progress) == 2, captured.err  # one plain line per finished run, nothing else
    for number, (order, line) in enumerate(zip((2, 3), progress), start=1):
        assert re.fullmatch(rf"run {number} of 2 done: order {order} \(\d+\.\d s\)", line), line


def test_plan_line_wording(tmp_path):
    robot = bezga.Robot.preset("paper-limited")
    planner = bezga.Planner(robot, bezga.Scenario(points=40), bezga.GAConfig(population=6, generations=2))
    result = dataclasses.replace(planner.plan(2), switches=1, gaps=1)
    line = run_lines("order 2", result)[0]
    assert "1 switch," in line and "1 point with none" in line and "1 switches" not in line


# -- run files --------------------------------------------------------------------------------------


def test_keys_and_reach_are_reported_in_one_pass(tmp_path, capsys):
    path = run_file(
        tmp_path,
        SMALL.replace("[scenario]", "[scenario]\nstart = [3.0, 0.0, 0.5]").replace("population = 8", "population = 1"),
    )
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err
    assert "ga.population" in err and "out of reach" in err, err


def test_output_is_relative_to_the_run_file_as_robot_files_are(tmp_path, monkeypatch, capsys):
    folder = tmp_path / "runs"
    folder.mkdir()
    path = run_file(folder, SMALL.replace("orders = [2, 3]", "orders = [2]"))
    monkeypatch.chdir(tmp_path)
    assert bezga.io.config.load_config(path).output == folder / "out"
    missing = run_file(folder, SMALL.replace('preset = "paper-limited"', 'file = "robots/none.toml"'), "m.toml")
    assert main(["plan", str(missing)]) == 2
    assert "relative to the run file's folder" in capsys.readouterr().err


# -- bezga survey -----------------------------------------------------------------------------------


def test_survey_says_why_a_line_has_no_configuration(capsys):
    assert main(["survey", "--robot", "abb-irb2400", "--out", ""]) == 0
    out = capsys.readouterr().out
    assert "1000 points with none" in out
    assert "out of abb-irb2400's reach" in out or "joint limits" in out, out


def test_survey_numbers_points_from_0(capsys):
    assert (
        main(
            [
                "survey",
                "--robot",
                "paper-limited",
                "--start",
                "-0.1",
                "0.2",
                "0.7",
                "--goal",
                "0.1",
                "-0.2",
                "0.5",
                "--out",
                "",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "(point numbers 0-based)" in out and "none            133 points: (438-570)" in out
