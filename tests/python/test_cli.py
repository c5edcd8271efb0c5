"""The command line: every subcommand in-process through ``main([...])``, one real ``python -m bezga``.

``bezga paper --quick`` runs once for the module (it is the slowest test here) and the ``show``
and ``plot`` tests read its logs.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import bezga
from bezga.cli import main

PNG = b"\x89PNG\r\n\x1a\n"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

needs_planner = pytest.mark.skipif(not hasattr(bezga, "Planner"), reason="bezga.Planner not built yet (temporary)")


def is_png(path: Path) -> bool:
    return path.is_file() and path.stat().st_size > 1000 and path.read_bytes()[:8] == PNG


def small_run(tmp_path: Path, extra: str = "", name: str = "run.toml") -> Path:
    path = tmp_path / name
    path.write_text(
        textwrap.dedent("""
        orders = [2, 3]
        output = "out"
        [robot]
        preset = "paper-limited"
        [scenario]
        points = 60
        [ga]
        population = 8
        generations = 3
        """)
        + textwrap.dedent(extra),
        encoding="utf-8",
    )
    return path


def assert_user_error(capsys, code: int, *expected: str) -> str:
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("bezga: error: ")]
    assert errors, err
    for text in expected:
        assert any(text in line for line in errors), (text, err)
    return err


# -- entry points and help ------------------------------------------------------------------------


def test_python_m_bezga_help():
    proc = subprocess.run([sys.executable, "-m", "bezga", "--help"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    for command in ("paper", "plan", "survey", "show", "plot"):
        assert command in proc.stdout


@pytest.mark.parametrize("command", ["paper", "plan", "survey", "show", "plot"])
def test_help_on_every_subcommand(capsys, command):
    assert main([command, "--help"]) == 0
    assert f"usage: bezga {command}" in capsys.readouterr().out


def test_usage_errors_exit_2(capsys):
    assert main([]) == 2
    assert "bezga: error:" in capsys.readouterr().err
    assert main(["frobnicate"]) == 2
    assert "bezga: error:" in capsys.readouterr().err
    assert main(["paper"]) == 2  # --out is required
    assert "--out" in capsys.readouterr().err
    assert main(["survey", "--points", "many"]) == 2
    assert "bezga: error:" in capsys.readouterr().err


def test_version(capsys):
    assert main(["--version"]) == 0
    assert bezga.__version__ in capsys.readouterr().out


# -- bezga paper ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    if not hasattr(bezga, "Planner"):
        pytest.skip("bezga.Planner not built yet (temporary)")
    out = tmp_path_factory.mktemp("paper")
    code = main(["paper", "--quick", "--quiet", "--out", str(out), "--seed", "3"])
    return code, out


def test_paper_quick_exit_and_files(paper_run):
    code, out = paper_run
    assert code == 0
    for preset in ("paper", "paper-limited"):
        folder = out / preset
        figures = sorted(folder.glob("*.png"))
        assert len(figures) == 21, figures
        for name in (
            "fig03-straight-line",
            "fig04-straight-line-configurations",
            "fig05-fitness",
            "fig06-08a-paths",
            "fig09-order2-avoidance",
            "fig14-order4-obstacle",
            "fig15a-joint-angles",
            "fig15b-joint-angles-obstacle",
            "fig16a-executable-joint-angles",
            "fig16b-executable-joint-angles",
            "fig17a-executable-paths",
            "fig17b-order3-executable-avoidance",
        ):
            assert is_png(folder / f"{name}.png"), name
        assert all(is_png(f) for f in figures)
        logs = sorted((folder / "logs").glob("*.mcap"))
        runs = {"order2", "order3", "order4", "order2-obstacle", "order3-obstacle", "order4-obstacle"}
        assert {f.stem for f in logs} == {"straight-line", *runs, *(f"{r}-executable" for r in runs)}
    assert not list(out.rglob("*.tmp"))


def test_paper_quick_logs_hold_the_runs(paper_run):
    from bezga.io.log import read_log_bundle

    _, out = paper_run
    bundle = read_log_bundle(out / "paper-limited" / "logs" / "order3-obstacle.mcap")
    assert bundle.result.order == 3 and bundle.run == "complete"
    assert bundle.robot == bezga.Robot.preset("paper-limited")
    assert bundle.scenario.obstacles == (bezga.Box(min=(0.2, 0.3, 0.3), max=(0.4, 0.5, 0.6)),)
    assert bundle.ga.seed == 3 and bundle.result.generations_run >= 1
    order2 = read_log_bundle(out / "paper" / "logs" / "order2-obstacle.mcap")
    assert order2.scenario.obstacles == (
        bezga.Box(min=(-0.2, 0.1, -0.3), max=(0.0, 0.5, 0.6)),
    )  # docs/paper.md reading 7


def test_paper_summary_has_the_tables(paper_run):
    _, out = paper_run
    text = (out / "summary.md").read_text(encoding="utf-8")
    for heading in ("## 4.1 The straight line", "## 4.2 Table 4", "## 4.3 Table 5", "## 4.4 Smoothness"):
        assert heading in text
    assert "| | seed | bezga `paper` | bezga `paper-limited` |" in text
    assert "| order | source | status | max fitness | best generation | control points P1… | total available |" in text
    assert "| order | source | obstacle (m) | status | max fitness | best generation |" in text
    assert "| path | robot | status | max abs Δθ1 |" in text and "θ4 jumps | θ6 jumps" in text
    for number in ("832", "747.5", "695", "847", "1663", "1494", "1389", "633.5", "535.5", "663.5", "0.0011"):
        assert f"| {number}" in text or f"{number} " in text, number
    assert "reading 4" in text and "differ" in text
    assert "--quick" in text
    for preset in ("paper", "paper-limited"):  # one bezga row per order and preset in each table
        assert text.count(f"| 2 | bezga `{preset}` |") == 2
        assert text.count(f"| 4 | bezga `{preset}` |") == 2
    assert "(paper/fig05-fitness.png)" in text and "(paper-limited/logs/order4.mcap)" in text


def test_paper_executable_table_matches_an_independent_analysis(paper_run):
    """Each executable-objective row of summary.md is what analyse_path says of the logged path."""
    from bezga.io.log import read_log_bundle

    _, out = paper_run
    text = (out / "summary.md").read_text(encoding="utf-8")
    assert "## Beyond the seed: paths the arm can execute" in text
    section = text[text.index("## Beyond the seed") : text.index("## Files")]
    rows = [
        line.split(" | ") for line in section.splitlines() if line.startswith("| order 3 + box | `paper-limited` |")
    ]
    assert [r[2] for r in rows] == ["seed", "executable"]
    for row, stem in zip(rows, ("order3-obstacle", "order3-obstacle-executable")):
        bundle = read_log_bundle(out / "paper-limited" / "logs" / f"{stem}.mcap")
        assert bundle.ga.objective == ("executable" if "executable" in stem else "paper")
        report = bundle.result.analyse(bundle.robot, bundle.scenario)
        assert row[3] == bundle.result.status  # the result's own status, not the analysis' verdict
        assert row[4] == report.best_branch_name
        assert row[5].startswith(f"{report.coverage:.3f}")
        assert row[12] == f"{report.arm_clearance:.3f}"


def test_paper_bad_options(capsys, tmp_path):
    assert_user_error(capsys, main(["paper", "--quick", "--out", str(tmp_path), "--threads", "-1"]), "threads")
    assert_user_error(capsys, main(["paper", "--quick", "--out", str(tmp_path), "--seed", "-5"]), "seed")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert_user_error(capsys, main(["paper", "--quick", "--out", str(blocker / "sub")]), str(blocker))


# -- bezga show / plot ----------------------------------------------------------------------------


def test_show(paper_run, capsys):
    _, out = paper_run
    assert main(["show", str(out / "paper-limited" / "logs" / "order2.mcap")]) == 0
    text = capsys.readouterr().out
    assert "order" in text and "fitness" in text and "paper-limited" in text
    bundle = bezga.io.log.read_log_bundle(out / "paper-limited" / "logs" / "order2.mcap")
    assert f"status       {bundle.result.status}" in text and "run          complete" in text


def test_plot(paper_run, capsys, tmp_path):
    _, out = paper_run
    assert main(["plot", str(out / "paper" / "logs" / "order3-obstacle.mcap"), "--out", str(tmp_path / "figs")]) == 0
    written = [Path(line.removeprefix("wrote ")) for line in capsys.readouterr().out.splitlines()]
    assert written and all(is_png(p) for p in written)
    assert sorted(written) == sorted((tmp_path / "figs").glob("*.png"))


def test_show_and_plot_bad_input(capsys, tmp_path):
    assert_user_error(capsys, main(["show", str(tmp_path / "nope.mcap")]), "no such file")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file")
    assert_user_error(capsys, main(["show", str(junk)]), "junk.mcap")
    assert_user_error(capsys, main(["plot", str(junk), "--out", str(tmp_path / "f")]), "junk.mcap")
    assert_user_error(capsys, main(["show", str(tmp_path)]), "not a file")


# -- bezga plan -----------------------------------------------------------------------------------


@needs_planner
def test_plan(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    run = small_run(
        tmp_path,
        """
        [[scenario.obstacles]]
        min = [0.2, 0.3, 0.3]
        max = [0.4, 0.5, 0.6]
        """,
    )
    assert main(["plan", str(run)]) == 0  # with the progress bar
    captured = capsys.readouterr()
    assert "order 2" in captured.out and "summary.md" in captured.out
    out = tmp_path / "out"  # the file's `output`, relative to the run file's folder
    assert {f.stem for f in (out / "logs").glob("*.mcap")} == {"straight-line", "order2", "order3"}
    figures = sorted(out.glob("*.png"))
    assert len(figures) >= 6 and all(is_png(f) for f in figures)
    assert (out / "config.toml").read_text() == run.read_text()
    text = (out / "summary.md").read_text(encoding="utf-8")
    assert "| order | status | max fitness (7) | best generation |" in text and "min clearance" in text
    assert "| 1 (straight line) |" in text and "| 3 |" in text and "## Smoothness" in text


@needs_planner
def test_plan_with_the_executable_objective_reports_the_analysis(tmp_path, capsys):
    run = small_run(
        tmp_path,
        """
        objective = "executable"
        [[scenario.obstacles]]
        min = [0.2, 0.3, 0.3]
        max = [0.4, 0.5, 0.6]
        """,
    )
    assert main(["plan", str(run), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    text = (tmp_path / "out" / "summary.md").read_text(encoding="utf-8")
    assert "## What the analysis measured (objective `executable`)" in text
    from bezga.io.log import read_log_bundle

    bundle = read_log_bundle(tmp_path / "out" / "logs" / "order3.mcap")
    assert bundle.ga.objective == "executable"
    report = bundle.result.analyse(bundle.robot, bundle.scenario)
    row = next(line for line in text.splitlines() if line.startswith("| order 3 | ") and line.count("|") == 13)
    cells = row.split(" | ")
    assert cells[1] == bundle.result.status and cells[2] == report.best_branch_name
    assert cells[10] == f"{report.arm_clearance:.3f}"


def test_plan_with_a_chain_of_segments_from_the_run_file(tmp_path, capsys):
    run = tmp_path / "chain.toml"
    run.write_text(
        textwrap.dedent("""
        orders = [3]
        segments = 4
        [robot]
        preset = "paper-limited"
        [scenario]
        points = 200
        [ga]
        objective = "executable"
        population = 8
        generations = 3
        """),
        encoding="utf-8",
    )
    assert main(["plan", str(run), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    from bezga.io.log import read_log_bundle

    result = read_log_bundle(tmp_path / "out" / "logs" / "order3.mcap").result
    assert result.segments == 4 and result.control_points.shape == (4, 4, 3)
    np.testing.assert_allclose(result.control_points[1:, 0], result.control_points[:-1, -1])  # the chain is joined


@needs_planner
def test_plan_out_overrides_output_and_quiet_is_silent(tmp_path, capsys):
    run = small_run(tmp_path)
    assert main(["plan", str(run), "--out", str(tmp_path / "elsewhere"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    assert (tmp_path / "elsewhere" / "summary.md").is_file() and not (tmp_path / "out").exists()


def test_plan_config_errors_all_at_once(tmp_path, capsys):
    run = small_run(tmp_path, name="bad.toml").read_text().replace("population = 8", "population = 1")
    run += "\ncolour = 3\n[[scenario.obstacles]]\nmin = [0.4, 0, 0]\nmax = [0.2, 1, 1]\n"
    path = tmp_path / "bad.toml"
    path.write_text(run)
    err = assert_user_error(
        capsys,
        main(["plan", str(path)]),
        f"bezga: error: {path}: ga.population: ",
        f"bezga: error: {path}: ga.colour: unknown key",
        f"bezga: error: {path}: scenario.obstacles[0]: ",
    )
    assert len([line for line in err.splitlines() if line.startswith("bezga: error:")]) == 3
    assert not (tmp_path / "out").exists()


def test_plan_missing_file(tmp_path, capsys):
    assert_user_error(capsys, main(["plan", str(tmp_path / "nope.toml")]), "no such file", "nope.toml")


@needs_planner
def test_ctrl_c_writes_the_interrupted_log_and_exits_130(tmp_path, capsys, monkeypatch):
    real = bezga.Planner

    class Interrupting:
        """The real planner, with Ctrl-C arriving in generation 2 of every run."""

        def __init__(self, *args):
            self.inner = real(*args)

        def straight_line(self):
            return self.inner.straight_line()

        def evaluate(self, control_points):
            return self.inner.evaluate(control_points)

        def plan(self, order, segments="auto", progress=None):
            result = self.inner.plan(order, segments, progress=lambda generation, best, mean: generation < 2)
            interrupt = KeyboardInterrupt()
            interrupt.partial_result = result
            raise interrupt

    monkeypatch.setattr(bezga, "Planner", Interrupting)
    assert main(["plan", str(small_run(tmp_path)), "--out", str(tmp_path / "out"), "--quiet"]) == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and "order2.mcap" in err and "Traceback" not in err
    from bezga.io.log import read_log_bundle

    bundle = read_log_bundle(tmp_path / "out" / "logs" / "order2.mcap")
    assert bundle.result.interrupted and bundle.run == "interrupted"
    assert not (tmp_path / "out" / "logs" / "order3.mcap").exists()


# -- bezga survey ---------------------------------------------------------------------------------


def test_survey_the_seeds_line(tmp_path, capsys):
    assert main(["survey", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "robot paper:" in out and "1000 points, 4000 available configurations" in out
    figures = [tmp_path / "survey-line.png", tmp_path / "survey-configurations.png"]
    assert all(is_png(f) for f in figures)


def test_survey_the_infeasible_line(tmp_path, capsys):
    robot_file = EXAMPLES / "robots" / "paper-limited.toml"
    argv = [
        "survey",
        "--robot",
        str(robot_file),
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
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "133 points with none" in out and "(438-570)" in out and "wrote" not in out


def test_survey_options(tmp_path, capsys):
    assert (
        main(
            [
                "survey",
                "--robot",
                "paper-limited",
                "--points",
                "50",
                "--rpy",
                "0",
                "0",
                "0.1",
                "--out",
                str(tmp_path / "s"),
            ]
        )
        == 0
    )
    assert "50 points" in capsys.readouterr().out


def test_survey_bad_input(tmp_path, capsys):
    assert_user_error(capsys, main(["survey", "--robot", "nope", "--out", ""]), "unknown robot preset 'nope'")
    assert_user_error(capsys, main(["survey", "--robot", str(tmp_path / "arm.toml"), "--out", ""]), "no such file")
    bad = tmp_path / "bad-robot.toml"
    bad.write_text('unit = "grad"\n')
    assert_user_error(capsys, main(["survey", "--robot", str(bad), "--out", ""]), "unit", "dh")
    assert_user_error(capsys, main(["survey", "--points", "1", "--out", ""]), "bezga: error: --points: ")
    assert_user_error(capsys, main(["survey", "--start", "nan", "0", "0", "--out", ""]), "bezga: error: --start: ")


def test_show_and_the_plan_line_name_each_shape_with_the_tools_clearance(tmp_path, capsys):
    from bezga.commands.plan_summary import run_lines
    from bezga.io.log import write_log

    sphere = bezga.Sphere((0.15, 0.0, 0.62), 0.05)
    box = bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6))
    scene = bezga.Scenario(points=60, obstacles=[box, sphere])
    ga = bezga.GAConfig(population=10, generations=3)
    result = bezga.Planner(bezga.Robot.preset("paper-limited"), scene, ga).plan(3)
    tool = float((np.linalg.norm(result.path - np.asarray(sphere.center), axis=1) - sphere.radius).min())  # closed form
    log = write_log(tmp_path / "run.mcap", result, robot=bezga.Robot.preset("paper-limited"), scenario=scene, ga=ga)
    assert main(["show", str(log)]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("obstacles"))
    assert f"tool clearance box 0 {result.min_clearance[0]:.4f} m, sphere 0 {tool:.4f} m;" in line, line
    head = run_lines("order 3", result)[0]
    assert f"min clearance box 0 {result.min_clearance[0]:.3f}, sphere 0 {tool:.3f} m" in head, head
