"""Run files (bezga.io.config): defaults, the shipped examples, and one message per problem with its key path."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

import bezga
from bezga.io.config import SEED_GOAL, SEED_START, ConfigError, RunConfig, load_config, parse_config

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def write(tmp_path: Path, text: str, name: str = "run.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def problems(tmp_path: Path, text: str) -> list[str]:
    with pytest.raises(ConfigError) as info:
        load_config(write(tmp_path, text))
    return info.value.problems


# -- defaults and examples ------------------------------------------------------------------------


def test_empty_file_gives_the_seeds_run(tmp_path):
    config = load_config(write(tmp_path, ""))
    assert isinstance(config, RunConfig)
    assert config.robot == bezga.Robot.preset("paper")
    assert config.scenario == bezga.Scenario(start=SEED_START, goal=SEED_GOAL)
    assert config.scenario.points == 1000 and config.scenario.obstacles == ()
    assert config.ga == bezga.GAConfig()
    assert config.orders == (2, 3, 4)
    assert config.output == tmp_path / "results/run"  # relative to the run file's folder
    assert config.source == str(tmp_path / "run.toml")


def test_every_example_loads():
    files = sorted(EXAMPLES.glob("*.toml"))
    assert {f.name for f in files} >= {"seed-order3.toml", "seed-obstacle-order3.toml", "infeasible-line.toml"}
    for path in files:
        assert isinstance(load_config(path), RunConfig), path


def test_seed_examples():
    run = load_config(EXAMPLES / "seed-order3.toml")
    assert run.orders == (3,) and run.robot.name == "paper-limited"
    assert run.scenario == bezga.Scenario(start=SEED_START, goal=SEED_GOAL) and run.ga == bezga.GAConfig()
    boxed = load_config(EXAMPLES / "seed-obstacle-order3.toml")
    assert boxed.scenario.obstacles == (bezga.Box(min=(0.2, 0.3, 0.3), max=(0.4, 0.5, 0.6)),)
    assert boxed.scenario.safe_distance == 0.05 and boxed.scenario.reduction == -1.0


def test_infeasible_line_example_has_a_gap_under_paper_limited():
    run = load_config(EXAMPLES / "infeasible-line.toml")
    assert run.robot.name == "paper-limited"
    s = run.scenario
    line = bezga.survey(run.robot, bezga.straight_line(s.start, s.goal, s.points), s.rpy)
    assert s.points == 1000
    assert bezga.runs(~line.available.any(axis=1)) == [(438, 570)]  # as its comment says (0-based)
    assert bezga.survey(bezga.Robot.preset("paper"), line.points).total == 4000  # the seed's limits: no gap


def test_robot_file_matches_the_preset():
    robot = bezga.Robot.from_toml(EXAMPLES / "robots" / "paper-limited.toml")
    preset = bezga.Robot.preset("paper-limited")
    assert robot.name == preset.name
    for key in ("alpha", "a", "d", "offset", "lower", "upper"):
        np.testing.assert_allclose(getattr(robot, key), getattr(preset, key), rtol=0, atol=1e-15, err_msg=key)


def test_robot_by_file_relative_to_the_run_file(tmp_path):
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "arm.toml").write_text((EXAMPLES / "robots" / "paper-limited.toml").read_text())
    config = load_config(write(tmp_path, '[robot]\nfile = "robots/arm.toml"\n'))
    assert config.robot.name == "paper-limited"


def test_robot_as_a_full_table(tmp_path):
    config = load_config(
        write(
            tmp_path,
            """
        [robot]
        name = "mine"
        unit = "deg"
        [robot.dh]
        alpha = [90, 0, 90, -90, 90, 0]
        a = [0.1, 0.3, 0.11136, 0, 0, 0]
        d = [0.37, 0, 0, 0.3, 0, 0.105]
        [robot.limits]
        lower = [-170, -135, -170, -180, -125, -180]
        upper = [170, 35, 155, 180, 125, 180]
        """,
        )
    )
    assert config.robot.name == "mine"
    np.testing.assert_allclose(config.robot.upper, bezga.Robot.preset("paper-limited").upper, atol=1e-15)


def test_full_file_round_trip(tmp_path):
    config = load_config(
        write(
            tmp_path,
            """
        orders = [4, 2]
        output = "out/here"
        [robot]
        preset = "paper-limited"
        [scenario]
        start = [0, 0.2, 0.6]
        goal = [0.3, -0.1, 0.4]
        rpy = [0, 0, 0.5]
        points = 300
        arc_length = true
        safe_distance = 0.02
        reduction = -0.5
        [[scenario.obstacles]]
        min = [0.2, 0.3, 0.3]
        max = [0.4, 0.5, 0.6]
        [[scenario.obstacles]]
        min = [-0.1, 0, 0.3]
        max = [0.4, 0.4, 0.5]
        [ga]
        population = 30
        generations = 5
        crossover = 0.5
        mutation = 0.1
        tournament = 3
        elite = 2
        bounds = 0.6
        seed = 7
        early_stop = 3
        mutation_operator = "uniform"
        threads = 1
        objective = "paper"
        """,
        )
    )
    assert config.orders == (4, 2) and config.output == tmp_path / "out/here"
    s = config.scenario
    assert (s.start, s.rpy, s.points, s.arc_length, s.safe_distance, s.reduction) == (
        (0.0, 0.2, 0.6),
        (0.0, 0.0, 0.5),
        300,
        True,
        0.02,
        -0.5,
    )
    assert [b.min for b in s.obstacles] == [(0.2, 0.3, 0.3), (-0.1, 0.0, 0.3)]
    assert config.ga == bezga.GAConfig(
        population=30,
        generations=5,
        crossover=0.5,
        mutation=0.1,
        tournament=3,
        elite=2,
        bounds=0.6,
        seed=7,
        early_stop=3,
        mutation_operator="uniform",
        threads=1,
    )


def test_parse_config_takes_a_table():
    config = parse_config({"orders": [3], "ga": {"population": 10}}, "inline")
    assert config.orders == (3,) and config.ga.population == 10 and config.source == "inline"


# -- errors: one line per problem, with its key path ---------------------------------------------

ROBOT_TABLE = (
    "[robot.dh]\nalpha = [0,0,0,0,0,0]\na = [0,0,0,0,0,0]\nd = [0,0,0,0,0,0]\n"
    "[robot.limits]\nlower = [-1,-1,-1,-1,-1,-1]\nupper = [1,1,1,1,1,1]\n"
)

# (file, key path, a fragment of the message). Messages from bezga's own dataclasses are only
# matched loosely (their wording belongs to them); this module's own are matched exactly.
ONE_PROBLEM = [
    ("colour = 1", "colour", "unknown key"),
    ("orders = [1]", "orders[0]", "a Bézier order must be in [2, 10], got 1"),
    ("orders = [2, 2.5]", "orders[1]", "must be an integer"),
    ("orders = []", "orders", "must be a non-empty array"),
    ("orders = [3, 3]", "orders", "each order once"),
    ('orders = "2"', "orders", "must be a non-empty array"),
    ("output = 3", "output", "must be a non-empty string"),
    ("robot = 3", "robot", "must be a table"),
    ('[robot]\npreset = "nope"', "robot.preset", "'nope'"),
    ("[robot]\npreset = 3", "robot.preset", "must be a string"),
    ('[robot]\npreset = "paper"\nname = "x"', "robot.name", "not allowed with robot.preset"),
    ('[robot]\nfile = "missing.toml"', "robot.file", "no such file"),
    ('[robot]\nunit = "grad"\n' + ROBOT_TABLE, "robot.unit", "'grad'"),
    (ROBOT_TABLE.replace("[robot.limits]", "length = 1\n[robot.limits]"), "robot.dh.length", "unknown key"),
    (
        ROBOT_TABLE.replace("lower = [-1,", "lower = [1,").replace("upper = [1,", "upper = [0,"),
        "robot.limits.lower[0]",
        "above",
    ),
    ("[scenario]\ncolour = 1", "scenario.colour", "unknown key"),
    ("[scenario]\npoints = 1", "scenario.points", "got 1"),
    ("[scenario]\npoints = 1.5", "scenario.points", "integer"),
    ("[scenario]\nstart = [0, 1]", "scenario.start", "(2,)"),
    ('[scenario]\ngoal = ["a", "b", "c"]', "scenario.goal", "number"),
    ('[scenario]\narc_length = "yes"', "scenario.arc_length", "'yes'"),
    ("[scenario]\nsafe_distance = -0.1", "scenario.safe_distance", "-0.1"),
    ("[scenario]\nobstacles = 3", "scenario.obstacles", "must be an array of tables"),
    ("[[scenario.obstacles]]\nmin = [0, 0, 0]", "scenario.obstacles[0].max", "missing"),
    ("[[scenario.obstacles]]\nmin = [0, 0, 0]\nmax = [1, 1]", "scenario.obstacles[0].max", "(2,)"),
    (
        "[[scenario.obstacles]]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\ncolour = 1",
        "scenario.obstacles[0].colour",
        "unknown key",
    ),
    ("[[scenario.obstacles]]\nmin = [0, 0.1, -0.3]\nmax = [-0.2, 0.5, 0.6]", "scenario.obstacles[0]", "-0.2"),
    ("[ga]\npopulation = 1", "ga.population", "got 1"),
    ('[ga]\npopulation = "100"', "ga.population", "integer"),
    ("[ga]\ngenerations = 0", "ga.generations", "got 0"),
    ("[ga]\ncrossover = 1.5", "ga.crossover", "1.5"),
    ("[ga]\nmutation = -0.1", "ga.mutation", "-0.1"),
    ("[ga]\nbounds = 0", "ga.bounds", "got 0"),
    ("[ga]\nseed = -1", "ga.seed", "-1"),
    ('[ga]\nmutation_operator = "flip"', "ga.mutation_operator", "'flip'"),
    ("[ga]\nthreads = -2", "ga.threads", "-2"),
    ("[ga]\npopulation = 5\ntournament = 10", "ga.tournament", "got 10"),
    ("[ga]\npopulation = 5\nelite = 5", "ga.elite", "got 5"),
    ("[ga]\nsize = 5", "ga.size", "unknown key"),
    ("segments = 0", "segments", 'must be "auto" or an integer between 1 and 256, got 0'),
    ('segments = "two"', "segments", "got 'two'"),
    ("segments = 4\norders = [3]", "segments", 'needs ga.objective = "executable"'),
    ('segments = 4\norders = [2, 3]\n[ga]\nobjective = "executable"', "segments", "every order must be at least 3"),
]


@pytest.mark.parametrize("text, key, fragment", ONE_PROBLEM, ids=[k for _, k, _ in ONE_PROBLEM])
def test_each_problem_has_its_own_message(tmp_path, text, key, fragment):
    found = problems(tmp_path, text)
    assert len(found) == 1, found
    assert found[0].startswith(f"{key}: ") and fragment in found[0], found


def test_all_problems_at_once(tmp_path):
    path = write(
        tmp_path,
        """
        orders = [2, 11]
        colour = "red"
        [robot]
        preset = "paper-limited"
        [scenario]
        points = 1
        colour = "blue"
        [[scenario.obstacles]]
        min = [0.2, 0.3, 0.3]
        max = [0.4, 0.5, 0.6]
        [[scenario.obstacles]]
        min = [0.4, 0.3, 0.3]
        max = [0.2, 0.5, 0.6]
        [ga]
        population = 1
        crossover = 2
        """,
    )
    with pytest.raises(ConfigError) as info:
        load_config(path)
    error = info.value
    assert isinstance(error, ValueError)
    expected = [
        ("orders[1]", "got 11"),
        ("colour", "unknown key"),
        ("scenario.points", "got 1"),
        ("scenario.colour", "unknown key"),
        ("scenario.obstacles[1]", "0.4"),
        ("ga.population", "got 1"),
        ("ga.crossover", "got 2"),
    ]
    assert len(error.problems) == len(expected), error.problems
    for key, fragment in expected:
        assert any(p.startswith(f"{key}: ") and fragment in p for p in error.problems), (key, error.problems)
    lines = str(error).splitlines()
    assert len(lines) == len(expected) and all(line.startswith(f"{path}: ") for line in lines)


def test_not_toml(tmp_path):
    found = problems(tmp_path, "orders = [2, 3\n")
    assert len(found) == 1 and found[0].startswith("not valid TOML")


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_config(tmp_path / "nope.toml")


def test_not_text_and_too_deep(tmp_path):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"orders = [2]\n\xff\xfe\n")
    with pytest.raises(ConfigError, match="not UTF-8"):
        load_config(binary)
    deep = tmp_path / "deep.toml"
    deep.write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ConfigError, match="nested too deeply"):
        load_config(deep)
    with pytest.raises(ConfigError, match="folder"):
        load_config(tmp_path)
