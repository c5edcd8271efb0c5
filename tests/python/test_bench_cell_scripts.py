"""Smoke runs of the cell's benchmark scripts (bench/bench_cell.py, bench_mesh_distance.py,
bench_capsule_fit.py) on a few queries or configurations: each runs to the end and prints the
table bench/RESULTS.md records, with the rows and values it promises."""

import re
import subprocess
import sys
from pathlib import Path

from bezga.result import STATUSES

BENCH = Path(__file__).resolve().parents[2] / "bench"


def run(script: str, *args: str) -> str:
    done = subprocess.run(
        [sys.executable, str(BENCH / script), *args], capture_output=True, text=True, timeout=600, check=False
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def table_rows(output: str, first_cell: str) -> list[list[str]]:
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in output.splitlines() if line.startswith("| ")]
    return [r for r in rows if re.fullmatch(first_cell, r[0])]


def test_bench_cell_one_small_query():
    out = run(
        "bench_cell.py",
        *("--queries", "1", "--points", "30", "--population", "6", "--generations", "2"),
        *("--grid", "2", "--torus", "12", "6", "--cloud", "200"),
    )
    # the table's and the four panels' faces of 2 x 2 quads (48 triangles each), the torus's 12 x 6 quads
    assert "cell: 384 triangles, 200 points" in out
    (query,) = table_rows(out, r"\d+")
    assert query[0] == "0" and query[1] in STATUSES and query[4] in STATUSES
    assert all(float(query[k]) > 0 for k in (3, 6))  # the times
    (boxes,) = table_rows(out, "7 boxes")
    (cell,) = table_rows(out, r"6 meshes \(384 triangles\) \+ 200 points")
    assert float(boxes[2]) > 0 and boxes[3] == "1.00"
    build, median, ratio = float(cell[1]), float(cell[2]), float(cell[3])
    assert build > 0 and median > 0
    # The medians are printed to 0.1 ms and the ratio, taken from the unrounded medians, to 0.01.
    box_median = float(boxes[2])
    assert (median - 0.05) / (box_median + 0.05) - 0.005 <= ratio <= (median + 0.05) / (box_median - 0.05) + 0.005
    assert float(boxes[4]) > 0 and float(cell[4]) > 0  # the wall times
    # the final check's clearance search per sample, timed both ways, and its exact queries
    assert float(boxes[5]) >= 0 and float(cell[5]) > 0 and float(cell[6]) > 0
    assert re.fullmatch(r"\d+ of \d+ samples", cell[7]) and int(cell[7].split()[0]) > 0


def test_bench_mesh_distance_twenty_configurations():
    out = run("bench_mesh_distance.py", "--configurations", "20", "--timed", "5", "--repeats", "1")
    rows = table_rows(out, r"[1-6]")
    assert [r[0] for r in rows] == ["1", "2", "3", "4", "5", "6"]
    for r in rows:
        assert int(r[1]) > 0 and float(r[2]) > 0  # the link's triangles and its capsule's radius
        assert float(r[3]) >= 0  # the smallest margin (the script itself fails on a negative one)
        assert 0 <= int(r[6]) <= 20
    assert "The margin is never negative" in out
    for name in ("robot.clearance", "robot.self_collision", "robot.arm_clearance"):
        assert re.search(rf"- {re.escape(name)}.*: [0-9.]+ us per configuration", out), name
    assert re.search(r"self-collision with the SRDF's allowed pairs: \d+", out)


def test_bench_capsule_fit_few_points():
    out = run("bench_capsule_fit.py", "--points", "50")
    rows = table_rows(out, r"[1-6]")
    assert [r[0] for r in rows] == ["1", "2", "3", "4", "5", "6"]
    for r in rows:
        assert int(r[1]) > 0 and int(r[2]) >= 1 and float(r[3]) >= 1  # triangles, capsules, volume ratio
