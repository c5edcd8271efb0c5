"""``bezga batch``: results against direct Planner calls, engines agreeing bit for bit, resuming after an
interruption (injected, and a real SIGINT), bad rows and malformed tables.

Tiny GA runs (population 10, 5 generations, 50 points): the whole file takes seconds, except the
Ray test, which starts one local Ray for the module (about 10 s).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import bezga
from bezga import batch
from bezga.batch import plan as batch_plan
from bezga.cli import main
from bezga.io.log import read_log

A, B = (-0.1, 0.2, 0.7), (0.3, -0.1, 0.4)
BOX = [0.2, 0.3, 0.3, 0.4, 0.5, 0.6]
GA = dict(population=10, generations=5)
POINTS = 50

# (id, start, goal, order, seed, obstacles or None, rpy or None); two bad rows
GOOD = [
    ("line", A, B, 3, 0, None, None),
    ("box", A, B, 3, 1, [BOX], None),
    ("order2", A, B, 2, 2, [], None),
    ("tilted", (0.3, 0.2, 0.3), (0.35, -0.2, 0.35), 4, 3, None, (0.0, 0.2, 0.0)),
]
BAD = [
    ("far", (2.0, 0.0, 0.5), B, 3, 4, None, None, "start"),  # out of reach
    ("inverted", A, B, 3, 5, [[0.4, 0.3, 0.3, 0.2, 0.5, 0.6]], None, "obstacles[0]"),  # xmin > xmax
]


def settings_file(
    tmp_path: Path, generations: int = GA["generations"], points: int = POINTS, population: int = GA["population"]
) -> Path:
    path = tmp_path / "settings.toml"
    path.write_text(
        textwrap.dedent(f"""
        orders = [3]
        [robot]
        preset = "paper-limited"
        [scenario]
        points = {points}
        [ga]
        population = {population}
        generations = {generations}
        """),
        encoding="utf-8",
    )
    return path


def csv_cell(value) -> str:
    return "" if value is None else '"' + json.dumps(value) + '"'


HEADER = "id,start_x,start_y,start_z,goal_x,goal_y,goal_z,order,seed,obstacles,rpy"


def write_csv(path: Path, rows, header: str = HEADER) -> Path:
    lines = [header]
    for qid, start, goal, order, seed, boxes, rpy, *_ in rows:
        lines.append(
            ",".join(
                [
                    qid,
                    *map(repr, start),
                    *map(repr, goal),
                    str(order),
                    str(seed),
                    csv_cell(boxes),
                    csv_cell(None if rpy is None else list(rpy)),
                ]
            )
        )
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def results(out: Path) -> pa.Table:
    return pq.read_table(out / batch.RESULTS)


def without_time(table: pa.Table) -> pa.Table:
    return table.drop_columns(["time_s"])


@pytest.fixture
def queries(tmp_path):
    return write_csv(tmp_path / "queries.csv", GOOD[:2] + BAD[:1] + GOOD[2:] + BAD[1:])


@pytest.fixture
def settings(tmp_path):
    return settings_file(tmp_path)


# -- results ----------------------------------------------------------------------------------------


def test_local_batch_matches_direct_planner_calls(tmp_path, queries, settings, limited):
    run = batch.run_batch(queries, settings, tmp_path / "out", workers=2)
    assert (run.queries, run.written, run.ran, run.skipped, run.failed) == (6, 6, 6, 0, 2)
    rows = {r["id"]: r for r in results(tmp_path / "out").to_pylist()}
    assert [r["id"] for r in results(tmp_path / "out").to_pylist()] == [
        "line",
        "box",
        "far",
        "order2",
        "tilted",
        "inverted",
    ]
    for qid, start, goal, order, seed, boxes, rpy in GOOD:
        scenario = bezga.Scenario(
            start=start,
            goal=goal,
            rpy=rpy or (0.0, 0.0, 0.0),
            points=POINTS,
            obstacles=[bezga.Box(b[:3], b[3:]) for b in boxes or []],
        )
        direct = bezga.Planner(limited, scenario, bezga.GAConfig(**GA, seed=seed, threads=1)).plan(order)
        row = rows[qid]
        assert (row["status"], row["reason"]) == (direct.status, direct.reason) and row["error"] is None
        assert (row["order"], row["seed"], row["objective"]) == (order, seed, "paper")
        assert np.array_equal(np.array(row["control_points"]), direct.control_points)  # bit for bit
        assert row["fitness"] == direct.best_fitness
        assert (row["switches"], row["total_available"]) == (direct.switches, direct.total_available)
        assert row["success"] == (direct.status == "executable")
        if boxes:
            assert row["min_clearance"] == direct.min_clearance.min()
        else:
            assert row["min_clearance"] is None
        report = bezga.analyse_path(
            limited, direct.path, rpy=scenario.rpy, obstacles=scenario.obstacles, safe_distance=scenario.safe_distance
        )
        assert (row["coverage"], row["one_branch"], row["arm_clearance"]) == (
            report.coverage,
            report.executable,
            report.arm_clearance,
        )
        assert row["time_s"] > 0
    for qid, *_, field in BAD:
        row = rows[qid]
        assert row["status"] == "error" and row["success"] is None and row["control_points"] is None
        assert field in row["error"], row["error"]


def test_engines_give_identical_tables(tmp_path, queries, settings):
    tables = {}
    for engine, workers in (("pool", 2), ("threads", 2), ("inprocess", 2), ("inprocess", 1)):
        out = tmp_path / f"{engine}{workers}"
        batch.run_batch(queries, settings, out, engine=engine, workers=workers)
        tables[engine, workers] = without_time(results(out))
    first = tables["pool", 2]
    assert all(t.equals(first) for t in tables.values())


def test_parquet_list_columns_give_the_csv_results(tmp_path, queries, settings):
    rows = [
        {
            "id": q,
            "start": list(s),
            "goal": list(g),
            "order": o,
            "seed": seed,
            "obstacles": boxes,
            "rpy": None if rpy is None else list(rpy),
        }
        for q, s, g, o, seed, boxes, rpy, *_ in GOOD[:2] + BAD[:1] + GOOD[2:] + BAD[1:]
    ]
    table = pa.Table.from_pylist(
        rows,
        schema=pa.schema(
            [
                ("id", pa.string()),
                ("start", pa.list_(pa.float64())),
                ("goal", pa.list_(pa.float64())),
                ("order", pa.int64()),
                ("seed", pa.int64()),
                ("obstacles", pa.list_(pa.list_(pa.float64()))),
                ("rpy", pa.list_(pa.float64())),
            ]
        ),
    )
    pq.write_table(table, tmp_path / "queries.parquet")
    batch.run_batch(tmp_path / "queries.parquet", settings, tmp_path / "pq", engine="inprocess")
    batch.run_batch(queries, settings, tmp_path / "csv", engine="inprocess")
    assert without_time(results(tmp_path / "pq")).equals(without_time(results(tmp_path / "csv")))


def test_defaults_ids_and_logs(tmp_path, settings):
    path = tmp_path / "q.csv"
    path.write_text(
        "start_x,start_y,start_z,goal_x,goal_y,goal_z,log\n"
        "-0.1,0.2,0.7,0.3,-0.1,0.4,true\n-0.1,0.2,0.7,0.3,-0.1,0.4,\n",
        encoding="utf-8",
    )
    batch.run_batch(path, settings, tmp_path / "out", engine="inprocess")
    rows = results(tmp_path / "out").to_pylist()
    assert [r["id"] for r in rows] == [0, 1]  # row numbers
    assert [(r["order"], r["seed"]) for r in rows] == [(3, 0), (3, 0)]  # the settings' order and seed
    assert rows[0]["log"] == "logs/0.mcap" and rows[1]["log"] is None
    assert sorted(p.name for p in (tmp_path / "out" / "logs").iterdir()) == ["0.mcap"]
    logged = read_log(tmp_path / "out" / "logs" / "0.mcap")
    assert np.array_equal(logged.control_points, np.array(rows[0]["control_points"]))
    assert rows[0]["control_points"] == rows[1]["control_points"]


def test_objective_and_goal_rpy_columns_reach_the_planner(tmp_path, settings, limited):
    path = tmp_path / "q.csv"
    path.write_text(
        f'id,start,goal,objective,goal_rpy\nturn,"{list(A)}","{list(B)}",executable,"[0.0, 0.3, 0.0]"\n',
        encoding="utf-8",
    )
    batch.run_batch(path, settings, tmp_path / "out", engine="inprocess")
    row = results(tmp_path / "out").to_pylist()[0]
    scenario = bezga.Scenario(start=A, goal=B, goal_rpy=(0.0, 0.3, 0.0), points=POINTS)
    direct = bezga.Planner(limited, scenario, bezga.GAConfig(**GA, objective="executable")).plan(3)
    assert (row["status"], row["reason"], row["objective"]) == (direct.status, direct.reason, "executable")
    assert np.array_equal(np.array(row["control_points"]), direct.control_points)
    assert row["fitness"] == direct.best_fitness


# -- bad rows and bad tables ------------------------------------------------------------------------


def test_bad_rows_report_the_field_and_the_batch_goes_on(tmp_path, settings):
    header = "id,start_x,start_y,start_z,goal_x,goal_y,goal_z,order,seed,objective,obstacles,rpy,log"
    good = "-0.1,0.2,0.7,0.3,-0.1,0.4"
    cases = {  # id: (cells after the id, text the error must contain)
        "ok": (f"{good},3,0,paper,,,", None),
        "text": ("abc,0.2,0.7,0.3,-0.1,0.4,3,0,paper,,,", "start_x must be a number, got 'abc'"),
        "nan": ("-0.1,0.2,nan,0.3,-0.1,0.4,3,0,paper,,,", "start_z must be finite"),
        "missing": ("-0.1,0.2,0.7,0.3,,0.4,3,0,paper,,,", "goal_y is missing"),
        "order": (f"{good},11,0,paper,,,", "order must be between 1 and 10, got 11"),
        "seed": (f"{good},3,-1,paper,,,", "seed must be in [0, 2**64)"),
        "half": (f"{good},3,3.5,paper,,,", "seed must be an integer, got '3.5'"),
        "big": (f"{good},3,18446744073709551615,paper,,,", None),  # exact, though "3.5" is in the column
        "objective": (f"{good},3,0,nope,,,", "objective must be"),
        "json": (f'{good},3,0,paper,"[[0.1,0.2",,', "obstacles must be a JSON array"),
        "corners": (f'{good},3,0,paper,"[[0.1,0.2,0.3]]",,', "obstacles[0] must be 6 numbers"),
        "rpy": (f'{good},3,0,paper,,"[0, 1]",', "rpy must be 3 numbers"),
        "log": (f"{good},3,0,paper,,,maybe", "log must be true or false"),
    }
    path = tmp_path / "q.csv"
    lines = [header, *(f"{qid},{cells}" for qid, (cells, _) in cases.items())]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    run = batch.run_batch(path, settings, tmp_path / "out", engine="inprocess")
    assert (run.written, run.failed) == (len(cases), len(cases) - 2)
    rows = {r["id"]: r for r in results(tmp_path / "out").to_pylist()}
    assert rows["ok"]["status"] != "error" and rows["big"]["status"] != "error"
    assert rows["big"]["seed"] == 2**64 - 1
    for qid, (_, expected) in cases.items():
        if expected is not None:
            assert rows[qid]["status"] == "error"
            assert expected in rows[qid]["error"], (qid, rows[qid]["error"])


@pytest.mark.parametrize(
    "content, expected",
    [
        ("id,start_x,start_y,start_z,goal_x,goal_y\na,0,0,0.5,0,0\n", "missing column goal_z"),
        ("id,start,goal_x,goal_y,goal_z\n", "no rows"),
        ("id,start_x,start_y,start_z,goal_x,goal_y,goal_z\na,0,0,0.5,0,0,0.5\na,0,0,0.5,0,0,0.6\n", "must be unique"),
        ("id,start_x,start_y,start_z,goal_x,goal_y,goal_z,sead\na,0,0,0.5,0,0,0.5,1\n", "unknown column 'sead'"),
        ("id,start,start_x,start_y,start_z,goal_x,goal_y,goal_z\n", "start is given twice"),
    ],
)
def test_malformed_table_exits_2_and_writes_nothing(tmp_path, capsys, settings, content, expected):
    path = tmp_path / "q.csv"
    path.write_text(content, encoding="utf-8")
    code = main(["batch", str(path), "--config", str(settings), "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err and expected in err and err.startswith("bezga: error: ")
    assert not (tmp_path / "out").exists()


def test_bad_options_and_settings_exit_2(tmp_path, capsys, queries, settings):
    out = str(tmp_path / "out")
    assert main(["batch", str(queries), "--config", str(settings), "--out", out, "--workers", "0"]) == 2
    assert "--workers: must be an integer between 1 and 1024, got 0" in capsys.readouterr().err
    assert (
        main(
            [
                "batch",
                str(queries),
                "--config",
                str(settings),
                "--out",
                out,
                "--engine",
                "ray",
                "--workers",
                "2",
                "--address",
                "auto",
            ]
        )
        == 2
    )
    assert "--workers: is for this machine (or a local Ray), got 2 with address 'auto'" in capsys.readouterr().err
    assert main(["batch", str(tmp_path / "q.txt"), "--config", str(settings), "--out", out]) == 2
    assert ".csv or .parquet" in capsys.readouterr().err
    several = tmp_path / "several.toml"
    several.write_text(settings.read_text().replace("orders = [3]", "orders = [2, 3]"), encoding="utf-8")
    orderless = tmp_path / "orderless.csv"
    orderless.write_text("start_x,start_y,start_z,goal_x,goal_y,goal_z\n-0.1,0.2,0.7,0.3,-0.1,0.4\n", encoding="utf-8")
    assert main(["batch", str(orderless), "--config", str(several), "--out", out]) == 2
    assert "missing column 'order' (the settings list several orders: 2, 3" in capsys.readouterr().err
    broken = tmp_path / "broken.toml"
    broken.write_text(settings.read_text().replace("population = 10", "population = 1"), encoding="utf-8")
    assert main(["batch", str(queries), "--config", str(broken), "--out", out]) == 2
    assert "ga.population: must be at least 2, got 1" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


# -- resuming ---------------------------------------------------------------------------------------


def test_interrupted_batch_resumes_without_rerunning_done_queries(tmp_path, queries, settings, monkeypatch):
    batch.run_batch(queries, settings, tmp_path / "whole", engine="inprocess")
    whole = without_time(results(tmp_path / "whole"))
    real, calls = batch_plan.plan_query, []

    def interrupt_at_4(settings_, query):
        calls.append(query.id)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(settings_, query)

    monkeypatch.setattr(batch_plan, "plan_query", interrupt_at_4)
    with pytest.raises(KeyboardInterrupt) as info:
        batch.run_batch(queries, settings, tmp_path / "out", engine="inprocess")
    run = info.value.batch_run
    assert run.interrupted and (run.written, run.ran) == (3, 3)
    assert without_time(results(tmp_path / "out")).equals(whole.slice(0, 3))  # written on interruption

    calls.clear()
    monkeypatch.setattr(batch_plan, "plan_query", lambda s, q: calls.append(q.id) or real(s, q))
    run = batch.run_batch(queries, settings, tmp_path / "out", engine="inprocess")
    assert calls == ["order2", "tilted", "inverted"]  # only what was not done
    assert (run.ran, run.skipped) == (3, 3)
    assert without_time(results(tmp_path / "out")).equals(whole)

    # A changed query (and only it) runs again; a change of the shared settings reruns everything.
    row = "order2,-0.1,0.2,0.7,0.3,-0.1,0.4,2,"
    changed = queries.read_text().replace(row + "2", row + "7")
    queries.write_text(changed, encoding="utf-8")
    calls.clear()
    batch.run_batch(queries, settings, tmp_path / "out", engine="inprocess")
    assert calls == ["order2"]
    assert results(tmp_path / "out").column("seed").to_pylist()[3] == 7
    settings.write_text(settings.read_text().replace("generations = 5", "generations = 4"), encoding="utf-8")
    calls.clear()
    batch.run_batch(queries, settings, tmp_path / "out", engine="inprocess")
    assert len(calls) == 6


def test_a_line_torn_by_a_crash_runs_its_query_again(tmp_path, queries, settings):
    out = tmp_path / "out"
    batch.run_batch(queries, settings, out, engine="inprocess")
    whole = without_time(results(out))
    journal = out / batch.JOURNAL
    lines = journal.read_text().splitlines(keepends=True)
    journal.write_text("".join(lines[:-1]) + lines[-1][: len(lines[-1]) // 2], encoding="utf-8")  # no newline
    run = batch.run_batch(queries, settings, out, engine="inprocess")
    assert (run.ran, run.skipped) == (1, 5)
    assert without_time(results(out)).equals(whole)
    assert len(journal.read_text().splitlines()) == len(lines) + 1  # the torn line kept apart, then the new one
    assert batch.run_batch(queries, settings, out, engine="inprocess").ran == 0


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_stopped_batch_keeps_finished_rows_and_the_rerun_completes(tmp_path, stop):
    # Longer GA runs (tens of ms each), so that SIGINT arrives mid-batch; the default local engine.
    settings = settings_file(tmp_path, generations=30, points=300, population=30)
    rows = [(f"q{i}", A, B, 2 + i % 3, i, [BOX] if i % 2 else None, None) for i in range(120)]
    queries = write_csv(tmp_path / "queries.csv", rows)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "bezga", "batch", str(queries), "--config", str(settings), "--out", str(out)]
    env = {**os.environ, "OMP_WAIT_POLICY": "passive"}
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    journal = out / batch.JOURNAL
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and journal.read_text().count("\n") >= 5:
            break
        time.sleep(0.02)
    proc.send_signal(stop)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    kept = results(out)
    lines = journal.read_text().splitlines()
    assert 5 <= kept.num_rows == len(lines) < len(rows)  # everything finished is in the table

    done = subprocess.run(command + ["--quiet"], capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 0, done.stderr
    lines = journal.read_text().splitlines()
    assert len(lines) == len(rows)  # each query journaled once: none ran twice
    final = results(out)
    assert final.column("id").to_pylist() == [r[0] for r in rows]
    batch.run_batch(queries, settings, tmp_path / "whole", engine="inprocess", workers=1)
    assert without_time(final).equals(without_time(results(tmp_path / "whole")))


def test_help(capsys):
    assert main(["batch", "--help"]) == 0
    out = capsys.readouterr().out
    assert "usage: bezga batch" in out and "--engine {local,ray}" in out and "--address" in out


def test_progress_shows_counts_and_quiet_silences_it(tmp_path, capsys, queries, settings):
    assert main(["batch", str(queries), "--config", str(settings), "--out", str(tmp_path / "a"), "--workers", "1"]) == 0
    captured = capsys.readouterr()
    assert "done 4, failed 2, remaining 0" in captured.err and "queries/s" in captured.err
    assert (
        "6 queries, 2 failed (kept on a rerun; --retry-failed plans them again); ran 6, 0 already done" in captured.out
    )
    assert "with --engine local" in captured.out
    assert (
        main(
            [
                "batch",
                str(queries),
                "--config",
                str(settings),
                "--out",
                str(tmp_path / "b"),
                "--workers",
                "1",
                "--quiet",
            ]
        )
        == 0
    )
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""


# -- Ray --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'bezga[ray]')")
    import logging

    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level=logging.WARNING, log_to_driver=False)
    yield ray
    ray.shutdown()


def test_ray_engine_gives_the_local_table(tmp_path, queries, settings, local_ray):
    batch.run_batch(queries, settings, tmp_path / "local", engine="inprocess")
    run = batch.run_batch(queries, settings, tmp_path / "ray", engine="ray")
    assert run.engine == "ray" and local_ray.is_initialized()  # a Ray already running is used and left running
    assert without_time(results(tmp_path / "ray")).equals(without_time(results(tmp_path / "local")))
    assert math.isfinite(sum(results(tmp_path / "ray").column("time_s").to_pylist()))
    command = ["batch", str(queries), "--config", str(settings), "--out", str(tmp_path / "cli"), "--engine", "ray"]
    assert main(command + ["--quiet"]) == 0  # the command line's way in
    assert without_time(results(tmp_path / "cli")).equals(without_time(results(tmp_path / "local")))


def test_rerun_keeps_failed_rows_unless_retry_failed(tmp_path, queries, settings, monkeypatch):
    first = batch.run_batch(queries, settings, tmp_path / "out", engine="inprocess")
    assert (first.ran, first.failed) == (6, 2)
    real, calls = batch_plan.plan_query, []
    monkeypatch.setattr(batch_plan, "plan_query", lambda s, q: calls.append(q.id) or real(s, q))
    again = batch.run_batch(queries, settings, tmp_path / "out", engine="inprocess")
    assert (calls, again.ran, again.skipped, again.failed) == ([], 0, 6, 2)  # failed rows count as done
    retried = batch.run_batch(queries, settings, tmp_path / "out", engine="inprocess", retry_failed=True)
    assert sorted(calls) == sorted(r["id"] for r in results(tmp_path / "out").to_pylist() if r["status"] == "error")
    assert (retried.ran, retried.skipped, retried.failed) == (2, 4, 2)
