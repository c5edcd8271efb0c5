"""Hostile files, signals and full disks (issue 15): one regression test per class of failure.

Each test reproduces the original failure (a crash, a traceback, a hang, a write through a
planted symlink, a silent misread) and asserts what is promised instead: exit status 2 with one
``bezga: error:`` line naming the file, key or row, or the behaviour docs/reliability.md states.
"""

from __future__ import annotations

import errno
import io
import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

import bezga
from bezga import batch
from bezga.cli import main
from bezga.io import files as _files
from bezga.io import log as bezga_log
from bezga.io.config import load_config

A, B = (-0.1, 0.2, 0.7), (0.3, -0.1, 0.4)
HEADER = "id,start_x,start_y,start_z,goal_x,goal_y,goal_z,order,seed"


def run_file(tmp_path: Path, extra: str = "", name: str = "run.toml", points: int = 40) -> Path:
    path = tmp_path / name
    path.write_text(
        textwrap.dedent(f"""
        orders = [2]
        output = "out"
        [robot]
        preset = "paper-limited"
        [scenario]
        points = {points}
        [ga]
        population = 8
        generations = 2
        """)
        + textwrap.dedent(extra),
        encoding="utf-8",
    )
    return path


def settings_file(tmp_path: Path, generations: int = 2, points: int = 40, population: int = 8) -> Path:
    path = tmp_path / "settings.toml"
    path.write_text(
        textwrap.dedent(f"""
        orders = [2]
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


def queries_csv(path: Path, n: int = 4, header: str = HEADER) -> Path:
    rows = [header] + [",".join([f"q{i}", *map(repr, A), *map(repr, B), "2", str(i)]) for i in range(n)]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return path


def one_error(capsys, code: int, *expected: str) -> str:
    """Exit 2, no traceback, and every ``expected`` text on a ``bezga: error:`` line."""
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err, err
    errors = [line for line in err.splitlines() if line.startswith("bezga: error: ")]
    assert errors, err
    for text in expected:
        assert any(text in line for line in errors), (text, err)
    return err


@pytest.fixture(scope="module")
def small_log(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("log")
    robot = bezga.Robot.preset("paper-limited")
    scenario = bezga.Scenario(start=A, goal=B, points=30, obstacles=(bezga.Box((0.2, 0.3, 0.3), (0.4, 0.5, 0.6)),))
    ga = bezga.GAConfig(population=8, generations=2)
    result = bezga.Planner(robot, scenario, ga).plan(2)
    return bezga_log.write_log(folder / "run.mcap", result, robot=robot, scenario=scenario, ga=ga)


def rewrite_log(source: Path, target: Path, edit=None, metadata=None, compression=CompressionType.ZSTD) -> Path:
    """``source``'s messages written again to ``target``, each JSON payload through ``edit(topic, bytes)``."""
    with open(source, "rb") as f:
        reader = make_reader(f)
        records = list(reader.iter_messages())
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    with open(target, "wb") as out:
        writer = Writer(out, compression=compression)
        writer.start()
        channels = {}
        for schema, channel, message in records:
            if channel.topic not in channels:
                sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                channels[channel.topic] = writer.register_channel(channel.topic, channel.message_encoding, sid)
            data = edit(channel.topic, message.data) if edit else message.data
            writer.add_message(channels[channel.topic], message.log_time, data, message.publish_time)
        for name, values in (metadata or meta).items():
            writer.add_metadata(name, values)
        writer.finish()
    return target


# -- 1. a second signal during a batch ------------------------------------------------------------


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_two_signals_during_a_batch_never_abort(tmp_path, stop):
    """Two signals 5 ms apart, three times: exit 130 with the rows kept, never SIGABRT
    ("terminate called without an active exception" came about one run in three)."""
    settings = settings_file(tmp_path, generations=40, points=300, population=30)
    queries = queries_csv(tmp_path / "queries.csv", n=60)
    env = {**os.environ, "OMP_WAIT_POLICY": "passive"}
    for attempt in range(3):
        out = tmp_path / f"out{attempt}"
        command = [
            sys.executable,
            "-m",
            "bezga",
            "batch",
            str(queries),
            "--config",
            str(settings),
            "--out",
            str(out),
            "--workers",
            "2",
            "--quiet",
        ]
        proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        journal = out / batch.JOURNAL
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and proc.poll() is None:
            if journal.exists() and journal.read_text().count("\n") >= 2:
                break
            time.sleep(0.01)
        proc.send_signal(stop)
        time.sleep(0.005)
        proc.send_signal(stop)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode == 130, (attempt, proc.returncode, err)
        assert "terminate called" not in err and "Traceback" not in err, err
        kept = pq.read_table(out / batch.RESULTS)
        assert kept.num_rows == len(journal.read_text().splitlines()) >= 2
        assert "error" not in kept.column("status").to_pylist()  # a cancelled plan is never a row


def test_a_second_signal_cancels_the_plans_running(tmp_path):
    """The mechanism: cancel_running stops a plan in another thread at its next generation."""
    from bezga.batch import plan as batch_plan

    # Far more work than the 0.5 s before the cancel (about a minute): the plan can only end by it.
    settings = batch.BatchSettings.from_config(load_config(settings_file(tmp_path, generations=1_000_000, points=400)))
    query = batch.Query(index=0, id="q", cells={"start": list(A), "goal": list(B)})
    outcome = []
    worker = threading.Thread(target=lambda: outcome.append(_catch(batch_plan.plan_query, settings, query)))
    worker.start()
    time.sleep(0.5)
    batch_plan.cancel_running()
    worker.join(timeout=30)
    assert not worker.is_alive()
    assert outcome and isinstance(outcome[0], batch_plan.Cancelled)


def _catch(function, *args):
    try:
        return function(*args)
    except BaseException as exc:  # noqa: BLE001
        return exc


# -- 2. writes never follow a planted symlink -----------------------------------------------------


def test_plan_replaces_planted_symlinks_and_never_writes_through_them(tmp_path, capsys):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious", encoding="utf-8")
    out = tmp_path / "out"
    (out / "logs").mkdir(parents=True)
    for name in ("summary.md", "config.toml", "fitness.png", "logs/order2.mcap", "summary.md.tmp"):
        (out / name).symlink_to(victim)
    assert main(["plan", str(run_file(tmp_path)), "--out", str(out), "--quiet"]) == 0
    assert victim.read_text(encoding="utf-8") == "precious"
    for name in ("summary.md", "config.toml", "fitness.png", "logs/order2.mcap"):
        assert (out / name).is_file() and not (out / name).is_symlink(), name
    assert not [p for p in out.rglob("*.tmp") if not p.is_symlink()]  # no temporary file left


def test_trajectory_files_replace_planted_symlinks(tmp_path):
    robot = bezga.Robot.preset("paper-limited")
    q = np.linspace([0.0, -0.5, 0.3, 0.0, 0.6, 0.0], [0.4, -0.3, 0.5, 0.2, 0.9, 0.3], 50)
    traj = bezga.time_parameterize(robot, q)
    victim = tmp_path / "victim.txt"
    victim.write_text("precious", encoding="utf-8")
    for name, write in (("t.csv", traj.write_csv), ("t.parquet", traj.write_parquet)):
        (tmp_path / name).symlink_to(victim)
        write(tmp_path / name)
        assert (tmp_path / name).is_file() and not (tmp_path / name).is_symlink(), name
    assert victim.read_text(encoding="utf-8") == "precious"
    assert (tmp_path / "t.csv").read_text(encoding="utf-8").splitlines()[0].startswith("t,")
    assert not list(tmp_path.glob(".*.tmp"))


def test_a_planted_logs_link_or_journal_link_is_refused(tmp_path, capsys):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    (out / "logs").symlink_to(elsewhere)
    code = main(["plan", str(run_file(tmp_path)), "--out", str(out), "--quiet"])
    one_error(capsys, code, "logs", "symbolic link")
    assert list(elsewhere.iterdir()) == []

    victim = tmp_path / "victim.jsonl"
    victim.write_text("keep\n", encoding="utf-8")
    bout = tmp_path / "bout"
    bout.mkdir()
    (bout / batch.JOURNAL).symlink_to(victim)
    code = main(
        [
            "batch",
            str(queries_csv(tmp_path / "q.csv")),
            "--config",
            str(settings_file(tmp_path)),
            "--out",
            str(bout),
            "--quiet",
        ]
    )
    one_error(capsys, code, "journal.jsonl")
    assert victim.read_text(encoding="utf-8") == "keep\n"


def test_write_atomic_uses_a_fresh_temporary_name_each_time(tmp_path, monkeypatch):
    names = []
    real = _files.tempfile.mkstemp

    def spy(*args, **kwargs):
        fd, name = real(*args, **kwargs)
        names.append(name)
        return fd, name

    monkeypatch.setattr(_files.tempfile, "mkstemp", spy)
    for _ in range(3):
        _files.write_text(tmp_path / "summary.md", "x")
    assert len(set(names)) == 3 and all(Path(n).parent == tmp_path for n in names)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.md"]


# -- 3. decompression bombs -----------------------------------------------------------------------


def _bomb(path: Path, declared: int, actual: bytes) -> Path:
    """An MCAP file whose one chunk declares ``declared`` bytes uncompressed and holds zstd(actual)."""
    import zstandard
    from mcap.data_stream import RecordBuilder
    from mcap.records import Chunk, DataEnd, Footer, Header
    from mcap.stream_reader import MAGIC_SIZE  # noqa: F401 - the module has the magic's layout

    b = RecordBuilder()
    b.write(b"\x89MCAP0\r\n")
    Header(profile="", library="bomb").write(b)
    Chunk(
        message_start_time=0,
        message_end_time=0,
        uncompressed_size=declared,
        uncompressed_crc=0,
        compression="zstd",
        data=zstandard.compress(actual),
    ).write(b)
    DataEnd(data_section_crc=0).write(b)
    Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(b)
    b.write(b"\x89MCAP0\r\n")
    path.write_bytes(b.end())
    return path


def test_a_chunk_declaring_a_gigabyte_is_refused_before_decompression(tmp_path, capsys):
    path = _bomb(tmp_path / "bomb.mcap", 2**30, b"\0" * 1000)
    assert path.stat().st_size < 10_000
    code = main(["show", str(path)])
    one_error(capsys, code, str(path), "1,073,741,824 bytes uncompressed", "budget")


def test_a_chunk_lying_about_its_size_is_cut_off_at_the_declared_size(tmp_path, capsys, monkeypatch):
    path = _bomb(tmp_path / "liar.mcap", 1000, b"\0" * (64 * 2**20))  # 64 MiB in a few kB, declared 1000 bytes
    code = main(["show", str(path)])
    one_error(capsys, code, "truncated or corrupt MCAP file", "declares 1,000 bytes")


def test_the_budget_counts_every_chunk(tmp_path, small_log, monkeypatch):
    size = small_log.stat().st_size
    monkeypatch.setattr(bezga_log, "LOG_BUDGET_BYTES", 3 * size)  # the file and its records fit
    bezga_log.read_log(small_log)
    many = rewrite_log(small_log, tmp_path / "many.mcap", edit=lambda topic, data: data + b" " * 100_000)
    assert many.stat().st_size < 2 * size  # spaces compress: the file is small, its records are not
    with pytest.raises(ValueError, match="budget|more than the"):
        bezga_log.read_log(many)


# -- 4. tracebacks where exit 2 is promised -------------------------------------------------------


def test_plan_with_a_start_out_of_reach_exits_2_before_writing(tmp_path, capsys):
    path = (
        run_file(tmp_path, name="far.toml")
        .read_text(encoding="utf-8")
        .replace("[scenario]", "[scenario]\nstart = [3.0, 0.0, 0.5]")
    )
    (tmp_path / "far.toml").write_text(path, encoding="utf-8")
    code = main(["plan", str(tmp_path / "far.toml"), "--out", str(tmp_path / "out"), "--quiet"])
    one_error(capsys, code, "out of reach")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("topic", ["/config", "/result"])
def test_deeply_nested_json_in_a_log_exits_2(tmp_path, capsys, small_log, topic):
    deep = b"[" * 200_000 + b"]" * 200_000
    path = rewrite_log(small_log, tmp_path / "deep.mcap", edit=lambda t, data: deep if t == topic else data)
    for command in (["show", str(path)], ["plot", str(path), "--out", str(tmp_path / "fig")]):
        one_error(capsys, main(command), str(path), "nested too deeply")


def test_a_log_with_inconsistent_shapes_exits_2_in_plot(tmp_path, capsys, small_log):
    def shorten(topic, data):
        if topic != "/result":
            return data
        message = json.loads(data)
        angles = message["joint_angles"]
        angles["shape"][0] -= 1
        angles["values"] = angles["values"][:-1]
        return json.dumps(message).encode()

    path = rewrite_log(small_log, tmp_path / "shapes.mcap", edit=shorten)
    code = main(["plot", str(path), "--out", str(tmp_path / "fig")])
    one_error(capsys, code, str(path), "joint_angles has shape (29, 6), expected (30, 6)")


def test_uint64_ids_beyond_int64_are_refused_naming_the_row(tmp_path, capsys):
    table = pa.table({"id": pa.array([1, 2**64 - 1], pa.uint64()), "start": [list(A)] * 2, "goal": [list(B)] * 2})
    pq.write_table(table, tmp_path / "q.parquet")
    code = main(
        [
            "batch",
            str(tmp_path / "q.parquet"),
            "--config",
            str(settings_file(tmp_path)),
            "--out",
            str(tmp_path / "out"),
            "--quiet",
        ]
    )
    one_error(capsys, code, "18446744073709551615 in row 1", "as strings")
    assert not (tmp_path / "out").exists()


def test_a_read_only_folder_exits_2_naming_the_file(tmp_path, capsys, monkeypatch):
    # Root ignores permission bits, so the refusal a read-only folder gives is injected where it arises.
    real = _files.tempfile.mkstemp

    def refuse(*args, dir=None, **kwargs):
        if Path(dir).name == "logs":
            raise PermissionError(errno.EACCES, "Permission denied", str(Path(dir) / "x.tmp"))
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(_files.tempfile, "mkstemp", refuse)
    code = main(["plan", str(run_file(tmp_path)), "--out", str(tmp_path / "out"), "--quiet"])
    one_error(capsys, code, "straight-line.mcap: Permission denied")


def test_an_output_folder_that_is_not_writable_is_refused_first(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    monkeypatch.setattr(os, "access", lambda path, mode: Path(path) != out)
    code = main(["plan", str(run_file(tmp_path)), "--out", str(out), "--quiet"])
    one_error(capsys, code, f"{out}: the output folder is not writable")
    assert list(out.iterdir()) == []


def test_a_full_disk_exits_2_and_leaves_no_truncated_png(tmp_path, capsys, monkeypatch):
    from matplotlib.figure import Figure

    real = Figure.savefig

    def half_then_full(self, stream, **kwargs):
        buffer = io.BytesIO()
        real(self, buffer, **kwargs)
        stream.write(buffer.getvalue()[:100])  # part of the PNG, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", half_then_full)
    out = tmp_path / "out"
    code = main(["plan", str(run_file(tmp_path)), "--out", str(out), "--quiet"])
    one_error(capsys, code, "fitness.png: No space left on device")
    assert not list(out.glob("*.png")) and not list(out.rglob("*.tmp"))


def test_a_real_full_disk_exits_2_and_every_file_left_is_whole(tmp_path, capsys):
    """A 400 kB tmpfs (needs root, so skipped elsewhere): the plan fills it part way through."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=400k", "tmpfs", str(disk)], capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        code = main(["plan", str(run_file(tmp_path)), "--out", str(disk / "out"), "--quiet"])
        one_error(capsys, code, "No space left on device")
        # Since logs of executable paths carry their trajectory (issue 14), the disk may fill on a log,
        # before any PNG: whatever is there is whole.
        pngs = list((disk / "out").glob("*.png"))
        assert all(p.read_bytes()[-8:-4] == b"IEND" for p in pngs)  # every PNG there is whole
        for log in (disk / "out" / "logs").glob("*.mcap"):
            bezga_log.read_log(log)  # every log there reads
        assert not list((disk / "out").rglob("*.tmp"))
    finally:
        subprocess.run(["umount", str(disk)], check=False)


def test_a_genuine_bug_exits_1_with_please_report(tmp_path, capsys, monkeypatch):
    from bezga.experiments import jobs

    monkeypatch.setattr(jobs, "run_plan", lambda *a, **k: {}["a bug"])
    code = main(["plan", str(run_file(tmp_path)), "--out", str(tmp_path / "out"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 1 and "Traceback" in err and "KeyError" in err and "please report" in err


# -- 5. work that cannot fit is refused before it is allocated ------------------------------------


def test_a_population_beyond_memory_is_refused_with_the_estimate(tmp_path, capsys):
    path = run_file(tmp_path).read_text(encoding="utf-8").replace("population = 8", "population = 1000000000")
    (tmp_path / "big.toml").write_text(path, encoding="utf-8")
    t0 = time.perf_counter()
    code = main(["plan", str(tmp_path / "big.toml"), "--out", str(tmp_path / "out"), "--quiet"])
    one_error(capsys, code, "ga.population 1000000000", "GB", "available")
    assert time.perf_counter() - t0 < 5  # refused, not tried (bad_alloc came after 0.8 s of allocating)
    assert not (tmp_path / "out").exists()


def test_the_core_refuses_the_same_plan_for_api_users():
    planner = bezga.Planner(
        bezga.Robot.preset("paper-limited"),
        bezga.Scenario(start=A, goal=B, points=50),
        bezga.GAConfig(population=2_000_000_000, generations=1),
    )
    with pytest.raises(ValueError, match=r"needs about .* GB, more than the .* GB of memory available"):
        planner.plan(10)


def test_a_log_too_large_to_write_is_refused_before_planning(tmp_path, capsys):
    path = run_file(tmp_path, points=10_000_000)
    code = main(["plan", str(path), "--out", str(tmp_path / "out"), "--quiet"])
    one_error(capsys, code, "scenario.points", "10,000,000 points", f"at most {bezga_log.max_logged_points():,}")
    assert not (tmp_path / "out").exists()


def test_a_parquet_table_of_too_many_rows_is_refused_from_its_footer(tmp_path, capsys, monkeypatch):
    rows = batch.queries.MAX_ROWS + 1
    pq.write_table(
        pa.table({"start": pa.nulls(rows, pa.list_(pa.float64())), "goal": pa.nulls(rows, pa.list_(pa.float64()))}),
        tmp_path / "long.parquet",
    )
    monkeypatch.setattr(pq.ParquetFile, "read", lambda *a, **k: pytest.fail("the table was read"))
    code = main(
        [
            "batch",
            str(tmp_path / "long.parquet"),
            "--config",
            str(settings_file(tmp_path)),
            "--out",
            str(tmp_path / "out"),
            "--quiet",
        ]
    )
    one_error(capsys, code, f"{rows:,} rows, more than the {batch.queries.MAX_ROWS:,}")


# -- 6. a corrupt journal never blocks a rerun ----------------------------------------------------


def test_corrupt_journal_lines_are_reported_and_their_queries_run_again(tmp_path, capsys):
    queries, settings, out = queries_csv(tmp_path / "q.csv", n=6), settings_file(tmp_path), tmp_path / "out"
    assert main(["batch", str(queries), "--config", str(settings), "--out", str(out), "--quiet"]) == 0
    whole = pq.read_table(out / batch.RESULTS).drop_columns(["time_s"])
    journal = out / batch.JOURNAL
    lines = journal.read_text(encoding="utf-8").splitlines()
    entries = [json.loads(line) for line in lines]
    changed = dict(entries[3], row={**entries[3]["row"], "fitness": entries[3]["row"]["fitness"] + 1.0})
    lines[0] = json.dumps({"key": entries[0]["key"], "row": 5, "check": "0" * 16})  # AttributeError before
    lines[1] = "[" * 200_000  # RecursionError before
    lines[2] = json.dumps({**entries[2], "row": {**entries[2]["row"], "fitness": "abc"}})  # a message naming neither
    lines[3] = json.dumps(changed)  # a changed but valid value: went into the results unchecked
    journal.write_text("\n".join(lines) + "\n", encoding="utf-8")
    capsys.readouterr()
    assert main(["batch", str(queries), "--config", str(settings), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    for number, reason in (
        (1, "row: expected an object"),
        (2, "not JSON: nested too deeply"),
        (3, "row.fitness"),
        (4, "the checksum does not match"),
    ):
        assert f"{journal}:{number}: {reason}" in captured.err, captured.err
    assert "ran 4, 2 already done" in captured.out
    assert pq.read_table(out / batch.RESULTS).drop_columns(["time_s"]).equals(whole)


# -- 7. silent misreads ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "header, expected",
    [
        (HEADER.replace("goal_z", "start_x"), "column 'start_x' appears 2 times"),
        (HEADER + ",colour", "unknown column 'colour'"),
    ],
)
def test_duplicate_and_unknown_csv_columns_are_refused(tmp_path, capsys, header, expected):
    path = tmp_path / "q.csv"
    path.write_text(
        header
        + "\n"
        + ",".join(["a", *map(repr, A), *map(repr, B), "2", "0"] + (["red"] if "colour" in header else []))
        + "\n",
        encoding="utf-8",
    )
    code = main(["batch", str(path), "--config", str(settings_file(tmp_path)), "--out", str(tmp_path / "out")])
    one_error(capsys, code, str(path), expected)


# -- 8. no input hangs ----------------------------------------------------------------------------


def test_fifos_are_refused_for_every_input(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for name in ("fifo.toml", "fifo.csv", "fifo.mcap"):
        (tmp_path / name).symlink_to(fifo)
    settings = settings_file(tmp_path)
    queries = queries_csv(tmp_path / "q.csv")
    commands = [
        ["plan", "fifo.toml"],
        ["survey", "--robot", "fifo.toml", "--out", ""],
        ["show", "fifo.mcap"],
        ["plot", "fifo.mcap", "--out", "fig"],
        ["batch", "fifo.csv", "--config", str(settings), "--out", "b1"],
        ["batch", str(queries), "--config", "fifo.toml", "--out", "b2"],
    ]
    for command in commands:
        done = subprocess.run(
            [sys.executable, "-m", "bezga", *command], capture_output=True, text=True, timeout=60, cwd=tmp_path
        )
        assert done.returncode == 2, (command, done.stderr)
        assert "FIFO" in done.stderr and "Traceback" not in done.stderr, (command, done.stderr)


# -- 9. promises the docs make --------------------------------------------------------------------


def test_engine_ray_without_ray_writes_nothing(tmp_path, capsys, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "ray" else real(name, *a))
    out = tmp_path / "out"
    code = main(
        [
            "batch",
            str(queries_csv(tmp_path / "q.csv")),
            "--config",
            str(settings_file(tmp_path)),
            "--out",
            str(out),
            "--engine",
            "ray",
        ]
    )
    one_error(capsys, code, "needs Ray")
    assert not out.exists()


def test_a_second_batch_on_the_same_folder_is_told_who_holds_it(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    holder = batch.journal.lock_folder(out)  # another open file: flock conflicts as between processes
    try:
        code = main(
            [
                "batch",
                str(queries_csv(tmp_path / "q.csv")),
                "--config",
                str(settings_file(tmp_path)),
                "--out",
                str(out),
                "--quiet",
            ]
        )
        one_error(capsys, code, "another bezga batch", f"process {os.getpid()}")
        assert not (out / batch.JOURNAL).exists()
    finally:
        holder.close()
    assert (
        main(
            [
                "batch",
                str(queries_csv(tmp_path / "q.csv")),
                "--config",
                str(settings_file(tmp_path)),
                "--out",
                str(out),
                "--quiet",
            ]
        )
        == 0
    )


# -- 10. messages that help -----------------------------------------------------------------------


def test_a_structural_threshold_is_stated_as_a_tolerance():
    table = bezga.Robot.preset("paper").to_dict()
    table["dh"]["a"][1] = 1e-9
    with pytest.raises(
        ValueError, match=r"robot\.a\[1\].*must be positive: above the tolerance 1e-09 m, got 1(\.0+1)?e-09"
    ):
        bezga.Robot.from_dict(table)


@pytest.mark.parametrize("cut", [0.3, 0.6, 0.9, 0.99])
def test_a_truncated_log_says_so_with_the_offset(tmp_path, capsys, small_log, cut):
    data = small_log.read_bytes()
    path = tmp_path / "cut.mcap"
    path.write_bytes(data[: int(len(data) * cut)])
    code = main(["show", str(path)])
    one_error(capsys, code, str(path), "truncated or corrupt MCAP file (at byte ")


def test_a_huge_csv_cell_says_the_row_is_too_long(tmp_path, capsys, monkeypatch):
    # The reader's block is 16 MB; with a 1 MB block the 2.8 MB cell gives Arrow's
    # "straddling object straddles two block boundaries".
    monkeypatch.setattr(batch.queries, "_CSV_BLOCK", 2**20)
    path = tmp_path / "q.csv"
    path.write_text(
        HEADER
        + ",obstacles\n"
        + ",".join(["a", *map(repr, A), *map(repr, B), "2", "0"])
        + ",[]\n"
        + ",".join(["b", *map(repr, A), *map(repr, B), "2", "0"])
        + ',"'
        + "[" * int(2.8 * 2**20)
        + '"\n',
        encoding="utf-8",
    )
    code = main(["batch", str(path), "--config", str(settings_file(tmp_path)), "--out", str(tmp_path / "out")])
    err = one_error(capsys, code, str(path), "a row longer than 1 MB")
    assert "straddl" not in err


def test_a_nul_in_output_names_the_key(tmp_path, capsys):
    path = run_file(tmp_path).read_text(encoding="utf-8").replace('output = "out"', 'output = "o\\u0000ut"')
    (tmp_path / "nul.toml").write_text(path, encoding="utf-8")
    code = main(["plan", str(tmp_path / "nul.toml"), "--quiet"])
    one_error(capsys, code, "nul.toml: output:", "NUL")


def test_control_characters_from_a_log_are_escaped(tmp_path, capsys, small_log):
    evil = "\x1b]0;owned\x07\x1b[2J"
    path = rewrite_log(small_log, tmp_path / "evil.mcap", metadata={"bezga": {"status": "complete", "format": evil}})
    assert main(["show", str(path)]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out
    assert "\\x1b]0;owned\\x07" in out


# -- 11. fk's input changed by another thread -----------------------------------------------------


def test_the_core_reads_a_private_copy_of_the_input():
    from bezga._arrays import as_float_array

    q = np.zeros((1000, 6))
    array, _ = as_float_array(q, "q", (6,))
    assert not np.shares_memory(array, q)
    q[:] = np.nan  # what another thread could do after the check
    assert np.isfinite(array).all()


def test_fk_never_returns_nan_while_another_thread_writes_nans():
    robot = bezga.Robot.preset("paper")
    q = np.zeros((20_000, 6))
    stop = threading.Event()

    def vandal():
        while not stop.is_set():
            q[10_000:, 0] = np.nan
            q[10_000:, 0] = 0.0

    thread = threading.Thread(target=vandal)
    thread.start()
    try:
        for _ in range(40):
            try:
                poses = robot.fk(q)
            except ValueError as exc:
                assert "must be finite" in str(exc)
                continue
            assert np.isfinite(poses).all()
    finally:
        stop.set()
        thread.join()


# == Round two: files opened from logs and robot files, animations, stdout, signals, CSV bytes, limits ==


def add_trajectory(source: Path, target: Path, message: dict) -> Path:
    """``source`` with one /trajectory message (``message`` as JSON) appended, as a log of an executable path has."""
    rewrite_log(source, target)
    with open(source, "rb") as f:
        reader = make_reader(f)
        records = list(reader.iter_messages())
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    with open(target, "wb") as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        writer.start()
        channels = {}
        for schema, channel, record in records:
            if channel.topic not in channels:
                sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                channels[channel.topic] = writer.register_channel(channel.topic, channel.message_encoding, sid)
            writer.add_message(channels[channel.topic], record.log_time, record.data, record.publish_time)
        sid = writer.register_schema("bezga.Trajectory", "jsonschema", bezga_log.schema_text("bezga.Trajectory"))
        channel = writer.register_channel("/trajectory", "json", sid)
        stamp = records[-1][2].log_time + 1
        writer.add_message(channel, stamp, json.dumps(message).encode(), stamp)
        for name, values in meta.items():
            writer.add_metadata(name, values)
        writer.finish()
    return target


def trajectory_message(t, q, **fields) -> dict:
    """A /trajectory message as the writer encodes one: samples ``t`` (s) and ``q`` (rad), resting."""
    t, q = np.asarray(t, float), np.asarray(q, float)
    arrays = {
        "t": t,
        "q": q,
        "qd": np.zeros(q.shape),
        "qdd": np.zeros(q.shape),
        "tool_speed": np.zeros(len(t)),
        "s": np.linspace(0.0, 1.0, len(t)),
    }
    message = {name: bezga_log._encode_array(value, name) for name, value in arrays.items()}
    message.update(
        rate=100.0,
        duration=float(t[-1]) if len(t) else 0.0,
        optimal_duration=float(t[-1]) if len(t) else 0.0,
        max_velocity=[1.0] * 6,
        max_acceleration=[1.0] * 6,
        max_tool_speed="Infinity",
    )
    message.update(fields)
    return message


@pytest.fixture(scope="module")
def moving_log(small_log, tmp_path_factory) -> Path:
    """small_log with a short trajectory between two configurations inside the limits: something to animate."""
    robot = bezga.Robot.preset("paper-limited")
    middle = (np.array(robot.lower) + np.array(robot.upper)) / 2
    q = np.array([middle, middle + 0.1])
    return add_trajectory(
        small_log, tmp_path_factory.mktemp("moving") / "moving.mcap", trajectory_message([0.0, 0.5], q)
    )


# -- an OPW parameter file is a guarded input ---------------------------------------------------------


@pytest.mark.parametrize("target", ["fifo", "/dev/zero"])
def test_an_opw_file_that_is_a_fifo_or_a_device_is_refused(tmp_path, target):
    if target == "fifo":
        os.mkfifo(tmp_path / "fifo")
    robot = tmp_path / "robot.toml"
    robot.write_text(
        textwrap.dedent(f"""
        name = "yaml"
        opw = "{target}"
        [limits]
        lower = [-3.0, -3.0, -3.0, -3.0, -3.0, -3.0]
        upper = [3.0, 3.0, 3.0, 3.0, 3.0, 3.0]
        """),
        encoding="utf-8",
    )
    started = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "bezga", "survey", "--robot", str(robot), "--out", ""],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,
    )
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr and time.monotonic() - started < 30
    assert ("FIFO" if target == "fifo" else "character device") in done.stderr, done.stderr


def test_a_urdf_that_is_a_fifo_or_a_device_is_named_as_such(tmp_path):
    os.mkfifo(tmp_path / "fifo.urdf")
    for path in (tmp_path / "fifo.urdf", Path("/dev/null")):
        with pytest.raises(ValueError, match="is a (FIFO|character device).*not a URDF file"):
            bezga.Robot.from_urdf(path)
    with pytest.raises(FileNotFoundError, match="no such URDF file"):
        bezga.Robot.from_urdf(tmp_path / "missing.urdf")


# -- a log is self-contained ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "robot",
    [{"opw": "/etc/passwd"}, {"urdf": "/etc/hostname"}, {"file": "robot.toml"}, {"preset": "paper"}],
    ids=["opw", "urdf", "file", "preset"],
)
def test_a_log_opens_no_file_it_names(tmp_path, capsys, monkeypatch, small_log, robot):
    def never(*args, **kwargs):
        raise AssertionError(f"a log made bezga open {args}")

    monkeypatch.setattr(bezga.Robot, "from_urdf", never)
    monkeypatch.setattr(bezga.robot, "read_opw_yaml", never)
    monkeypatch.setattr(bezga.Robot, "from_toml", never)

    def edit(topic, data):
        if topic != "/config":
            return data
        config = json.loads(data)
        config["robot"] = {**robot, "limits": config["robot"]["limits"]}
        return json.dumps(config).encode()

    path = rewrite_log(small_log, tmp_path / "named.mcap", edit)
    for command in (
        ["show", str(path)],
        ["plot", str(path), "--out", str(tmp_path / "fig")],
        ["animate", str(path), "--out", str(tmp_path / "arm.gif")],
    ):
        err = one_error(capsys, main(command), f"robot.{next(iter(robot))}: names a file")
        assert "root:" not in err  # no line of /etc/passwd


def test_a_result_larger_than_its_settings_allow_is_refused_unread(tmp_path, capsys, monkeypatch, small_log):
    """Compressed zeros: a small file whose /result decompresses to far more JSON than its 30 points need."""

    def edit(topic, data):
        if topic != "/result":
            return data
        result = json.loads(data)
        result["fitness_history"]["values"] = [0] * 1_500_000
        return json.dumps(result).encode()

    path = rewrite_log(small_log, tmp_path / "zeros.mcap", edit)
    assert path.stat().st_size < 100_000
    decoded = []
    real = json.loads
    monkeypatch.setattr(bezga_log.json, "loads", lambda data, *a, **k: decoded.append(len(data)) or real(data, *a, **k))
    one_error(capsys, main(["show", str(path)]), "a /result message of", "that the log's own settings allow")
    assert max(decoded) < 2**20  # the /config only: the 3 MB of zeros were never parsed


def test_show_on_a_file_that_is_not_mcap_says_so(tmp_path, capsys):
    (tmp_path / "run.mcap").write_text("orders = [2]\n", encoding="utf-8")
    one_error(capsys, main(["show", str(tmp_path / "run.mcap")]), "not an MCAP file")


# -- animate: frame rates and trajectories from a log -------------------------------------------------


@pytest.mark.parametrize("fps", ["0.001", "1e-300", "1.7e308", "101", "nan", "inf"])
def test_animate_refuses_a_frame_rate_out_of_range(tmp_path, capsys, moving_log, fps):
    code = main(["animate", str(moving_log), "--out", str(tmp_path / "arm.gif"), "--fps", fps])
    one_error(capsys, code, "--fps must be a number from 0.01 to 100")
    assert not (tmp_path / "arm.gif").exists()


def _q(n: int) -> np.ndarray:
    return np.tile(np.array([0.1, -0.2, 0.3, 0.0, 0.5, 0.0]), (n, 1))


@pytest.mark.parametrize(
    "message, expected",
    [
        (trajectory_message([0.0, 1.0], _q(2), duration="Infinity"), "duration"),
        (trajectory_message([0.0, 1e308], _q(2)), "frames over"),
        (trajectory_message(np.arange(416) / 100, _q(3)), "q has shape (3, 6), expected (416, 6)"),
        (trajectory_message([], np.zeros((0, 6))), "at least one sample"),
        (trajectory_message([0.0, 0.2, 0.1], _q(3)), "never decrease"),
        (trajectory_message([0.0, 1.0], _q(2), rate=-5.0), "rate must be a positive number"),
    ],
    ids=["infinite-duration", "huge-duration", "q-shape", "empty", "backwards", "negative-rate"],
)
def test_animate_refuses_a_crafted_trajectory(tmp_path, capsys, small_log, message, expected):
    path = add_trajectory(small_log, tmp_path / "crafted.mcap", message)
    one_error(capsys, main(["animate", str(path), "--out", str(tmp_path / "arm.gif")]), expected)
    assert not (tmp_path / "arm.gif").exists()


def test_animate_replaces_a_planted_symlink_and_never_writes_through_it(tmp_path, capsys, moving_log):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me\n", encoding="utf-8")
    planted = tmp_path / "planted.gif"
    planted.symlink_to(victim)
    assert main(["animate", str(moving_log), "--out", str(planted), "--fps", "4"]) == 0
    assert victim.read_text(encoding="utf-8") == "keep me\n"
    assert not planted.is_symlink() and planted.read_bytes()[:6] == b"GIF89a"
    assert not list(tmp_path.glob(".*.tmp*"))


def test_animate_on_a_full_disk_names_the_file_and_leaves_no_torn_gif(tmp_path, capsys, monkeypatch, moving_log):
    from matplotlib import animation

    def full(self):
        with open(self.outfile, "wb") as f:
            f.write(b"GIF89a")  # the start of the file, then the disk is full
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(animation.PillowWriter, "finish", full)
    out = tmp_path / "arm.gif"
    one_error(
        capsys, main(["animate", str(moving_log), "--out", str(out), "--fps", "4"]), f"{out}: No space left on device"
    )
    assert not out.exists() and not list(tmp_path.glob(".*.tmp*"))


# -- a full stdout ------------------------------------------------------------------------------


def test_a_full_stdout_exits_2_with_one_error_line(tmp_path, small_log):
    queries = queries_csv(tmp_path / "q.csv", n=2)
    commands = [
        ["show", str(small_log)],
        ["survey", "--out", "", "--points", "50"],
        ["plan", str(run_file(tmp_path)), "--out", str(tmp_path / "plan")],
        ["batch", str(queries), "--config", str(settings_file(tmp_path)), "--out", str(tmp_path / "batch")],
    ]
    for command in commands:
        with open("/dev/full", "w") as full:
            done = subprocess.run(
                [sys.executable, "-m", "bezga", *command],
                stdout=full,
                stderr=subprocess.PIPE,
                text=True,
                timeout=120,
                cwd=tmp_path,
            )
        assert done.returncode == 2, (command, done.stderr)
        assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr, (command, done.stderr)
        errors = [line for line in done.stderr.splitlines() if "bezga:" in line]  # beside the progress bars
        assert errors == ["bezga: error: cannot write to standard output: No space left on device"], (command, errors)


# -- SIGTERM and SIGHUP are Ctrl-C ----------------------------------------------------------------


def _default_hangup():
    signal.signal(signal.SIGHUP, signal.SIG_DFL)  # as in a terminal, even when the tests run under nohup


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGHUP], ids=["SIGTERM", "SIGHUP"])
def test_sigterm_and_sighup_to_bezga_plan_exit_130_with_the_interrupted_log(tmp_path, stop):
    run = run_file(tmp_path, points=60)
    run.write_text(
        run.read_text(encoding="utf-8").replace("generations = 2", "generations = 100000000"), encoding="utf-8"
    )
    logs = tmp_path / "out" / "logs"
    with subprocess.Popen(
        [sys.executable, "-m", "bezga", "plan", str(run), "--quiet"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_hangup,
    ) as child:
        try:
            deadline = time.monotonic() + 60
            while not (logs / "straight-line.mcap").exists():  # written just before the GA starts
                assert child.poll() is None, child.communicate()
                assert time.monotonic() < deadline, "bezga plan never started its run"
                time.sleep(0.02)
            time.sleep(0.3)
            child.send_signal(stop)
            _, err = child.communicate(timeout=30)
        finally:
            if child.poll() is None:
                child.kill()
    assert child.returncode == 130, err
    assert "interrupted" in err and "order2.mcap" in err and "Traceback" not in err
    bundle = bezga_log.read_log_bundle(logs / "order2.mcap")
    assert bundle.run == "interrupted" and bundle.result.interrupted


# -- file names, run files and CSV bytes --------------------------------------------------------------


def test_a_run_file_name_that_is_not_utf8_is_refused_before_planning(tmp_path, capsys):
    name = os.fsdecode(os.fsencode(str(tmp_path)) + b"/run\xff.toml")
    Path(name).write_text(run_file(tmp_path).read_text(encoding="utf-8"), encoding="utf-8")
    one_error(capsys, main(["plan", name, "--quiet"]), "run\\udcff.toml", "not UTF-8")
    assert not (tmp_path / "out").exists()


def test_a_run_file_with_a_utf8_bom_is_read(tmp_path):
    path = run_file(tmp_path)
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes())
    config = load_config(path)
    assert config.orders == (2,) and config.scenario.points == 40


def test_a_deep_dotted_key_is_refused_before_tomllib(tmp_path, capsys):
    path = tmp_path / "deep.toml"
    path.write_text("orders = [2]\n[robot]\n" + ".".join(["k"] * 50_000) + " = 1\n", encoding="utf-8")
    started = time.monotonic()
    one_error(capsys, main(["plan", str(path), "--quiet"]), "deep.toml: line 3: a dotted key of more than 64 parts")
    assert time.monotonic() - started < 5


def test_a_key_of_the_largest_depth_is_still_read(tmp_path):
    path = tmp_path / "ok.toml"
    path.write_text(".".join(["k"] * 64) + " = 1\n", encoding="utf-8")
    assert _files.read_toml(path)["k"]["k"]["k"] is not None


def test_too_many_boxes_are_refused_before_any_is_built(tmp_path, capsys, monkeypatch):
    from bezga import scenario

    monkeypatch.setattr(scenario, "MAX_OBSTACLES", 3)
    box = "[[scenario.obstacles]]\nmin = [0.2, 0.3, 0.3]\nmax = [0.4, 0.5, 0.6]\n"
    path = run_file(tmp_path, extra=box * 4)
    one_error(capsys, main(["plan", str(path), "--quiet"]), "scenario.obstacles: 4 boxes, more than the 3")
    with pytest.raises(ValueError, match="obstacles: 4 boxes, more than the 3"):
        bezga.Scenario(obstacles=[bezga.Box((0, 0, 0), (1, 1, 1))] * 4)


def test_a_run_file_too_large_to_parse_quickly_is_refused_from_its_size(tmp_path, capsys):
    box = "[[scenario.obstacles]]\nmin = [0.2, 0.3, 0.3]\nmax = [0.4, 0.5, 0.6]\n"
    path = run_file(tmp_path, extra=box * (_files.TOML_MAX_BYTES // len(box) + 1))
    started = time.monotonic()
    one_error(
        capsys, main(["plan", str(path), "--quiet"]), f"more than the {_files.TOML_MAX_BYTES:,} a TOML file may have"
    )
    assert time.monotonic() - started < 2


def test_the_3d_figure_draws_every_box_in_one_artist(tmp_path, monkeypatch, small_log):
    from mpl_toolkits.mplot3d import Axes3D

    from bezga.viz import plots

    calls = []
    real = Axes3D.plot
    monkeypatch.setattr(Axes3D, "plot", lambda self, *a, **k: calls.append(1) or real(self, *a, **k))
    result = bezga_log.read_log(small_log)
    counts = []
    for n in (1, 40):
        calls.clear()
        boxes = [bezga.Box((0.2 + 0.01 * i, 0.3, 0.3), (0.25 + 0.01 * i, 0.5, 0.6)) for i in range(n)]
        plots.plot_path_3d({"order 2": result}, tmp_path / f"boxes{n}.png", obstacles=boxes)
        counts.append(len(calls))
    assert counts[0] == counts[1], counts  # the drawing does not grow with the boxes


@pytest.mark.parametrize("column", ["start_x", "seed"])
def test_a_bad_byte_in_one_csv_row_fails_only_that_row(tmp_path, capsys, column):
    queries = queries_csv(tmp_path / "q.csv", n=4)
    lines = queries.read_bytes().split(b"\n")
    if column == "start_x":
        lines[3] = lines[3].replace(b"-0.1", b"\xff\xfe-0.1", 1)  # row q2's start_x
    else:
        lines[3] = lines[3][:-1] + b"\xff2"  # row q2's seed, its last cell
    queries.write_bytes(b"\n".join(lines))
    out = tmp_path / "out"
    assert main(["batch", str(queries), "--config", str(settings_file(tmp_path)), "--out", str(out), "--quiet"]) == 0
    table = pq.read_table(out / batch.RESULTS).to_pylist()
    assert [r["status"] == "error" for r in table] == [False, False, True, False]  # only the bad row failed
    assert table[2]["error"].startswith(f"{column}: not UTF-8 text"), table[2]["error"]
    assert table[2]["order"] == 2 and table[2]["seed"] == (2 if column == "start_x" else None)  # what the row gave
    assert [r["seed"] for r in table if r["id"] != "q2"] == [0, 1, 3]


@pytest.mark.parametrize(
    "damage, expected",
    [
        (lambda line: line + b",extra", "line 4: expected 9 fields, got 10"),
        (lambda line: line.rsplit(b",", 2)[0], "line 4: expected 9 fields, got 7"),
        (lambda line: line.replace(b"q2,", b'"q2,', 1), "line 4"),
    ],
    ids=["extra-field", "missing-fields", "unterminated-quote"],
)
def test_csv_structure_errors_name_the_line(tmp_path, capsys, damage, expected):
    queries = queries_csv(tmp_path / "q.csv", n=6)
    lines = queries.read_bytes().split(b"\n")
    lines[3] = damage(lines[3])
    queries.write_bytes(b"\n".join(lines))
    code = main(
        ["batch", str(queries), "--config", str(settings_file(tmp_path)), "--out", str(tmp_path / "out"), "--quiet"]
    )
    one_error(capsys, code, "q.csv: " + expected)


def test_a_failed_row_keeps_the_order_seed_and_objective_it_gave(tmp_path):
    header = HEADER + ",obstacles"
    queries = tmp_path / "q.csv"
    queries.write_text(
        header + "\n" + ",".join(["bad", *map(repr, A), *map(repr, B), "3", "7", '"[[1, 2]]"']) + "\n", encoding="utf-8"
    )
    out = tmp_path / "out"
    assert main(["batch", str(queries), "--config", str(settings_file(tmp_path)), "--out", str(out), "--quiet"]) == 0
    row = pq.read_table(out / batch.RESULTS).to_pylist()[0]
    assert row["status"] == "error" and "obstacles[0]" in row["error"]
    assert (row["order"], row["seed"], row["objective"]) == (3, 7, bezga.GAConfig().objective)


# -- a batch's lock --------------------------------------------------------------------------------


def test_a_batch_removes_its_lock_and_takes_over_a_stale_one(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    (out / batch.journal.LOCK).write_text(dead.stdout, encoding="ascii")  # left by a batch that was killed
    queries, settings = queries_csv(tmp_path / "q.csv", n=2), settings_file(tmp_path)
    assert main(["batch", str(queries), "--config", str(settings), "--out", str(out), "--quiet"]) == 0
    assert f"a stale lock of process {dead.stdout.strip()}" in capsys.readouterr().err
    assert not (out / batch.journal.LOCK).exists()


# -- options and settings the command line refuses ---------------------------------------------------------


def test_an_option_given_twice_is_refused(tmp_path, capsys):
    code = main(["plan", str(run_file(tmp_path)), "--out", str(tmp_path / "a"), "--out", str(tmp_path / "b")])
    one_error(capsys, code, "option --out given twice")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_workers_beyond_the_bound_are_refused(tmp_path, capsys):
    code = main(
        [
            "batch",
            str(queries_csv(tmp_path / "q.csv")),
            "--config",
            str(settings_file(tmp_path)),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            str(10**20),
        ]
    )
    one_error(capsys, code, "--workers: must be an integer between 1 and 1024")


def test_a_worker_thread_the_machine_cannot_start_names_workers(tmp_path, capsys, monkeypatch):
    from concurrent.futures import ThreadPoolExecutor

    def refuse(self, *args, **kwargs):
        raise RuntimeError("can't start new thread")

    monkeypatch.setattr(ThreadPoolExecutor, "submit", refuse)
    code = main(
        [
            "batch",
            str(queries_csv(tmp_path / "q.csv")),
            "--config",
            str(settings_file(tmp_path)),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            "2",
            "--quiet",
        ]
    )
    one_error(capsys, code, "--workers: 2 is more than this machine starts")


def test_fk_names_q_when_out_shares_its_memory():
    robot = bezga.Robot.preset("paper")
    buffer = np.zeros(2 * 16)
    q = buffer[:12].reshape(2, 6)
    with pytest.raises(ValueError, match=r"out\.poses shares memory with q"):
        robot.fk(q, out=buffer.reshape(2, 4, 4))


# -- terminal escapes in everything printed ---------------------------------------------------------


def test_survey_escapes_a_robot_name(tmp_path, capsys):
    source = Path(__file__).parents[2] / "examples" / "robots" / "paper-limited.toml"
    text = source.read_text(encoding="utf-8")
    assert 'name = "' in text
    evil = tmp_path / "evil.toml"
    evil.write_text(text.replace('name = "', 'name = "\\u001b]0;owned\\u0007\\u001b[2J', 1), encoding="utf-8")
    assert main(["survey", "--robot", str(evil), "--out", "", "--points", "50"]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out
    assert "\\x1b]0;owned\\x07" in out


# == Round two: the core's classes ==========================================================

KR6_URDF = Path(__file__).resolve().parents[2] / "examples" / "robots" / "kuka-kr6-r700-sixx.urdf"


def kr6_with_links_after_the_tip(path: Path, extra: int) -> Path:
    parents = ["tool0"] + [f"extra_{i}" for i in range(extra - 1)]
    chain = "".join(
        f'<link name="extra_{i}"/><joint name="fix_{i}" type="fixed"><parent link="{parent}"/>'
        f'<child link="extra_{i}"/></joint>\n'
        for i, parent in enumerate(parents)
    )
    text = KR6_URDF.read_text(encoding="utf-8")
    at = text.rindex("</robot>")
    path.write_text(text[:at] + chain + text[at:], encoding="utf-8")
    return path


def bezga_command(*args: str, cwd: Path, env: dict | None = None, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "bezga", *args], capture_output=True, text=True, timeout=timeout, cwd=cwd, env=env
    )


def one_error_line(done: subprocess.CompletedProcess, *expected: str) -> str:
    """A subprocess's exit 2 with one ``bezga: error:`` line holding every ``expected`` text."""
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr, done.stderr
    errors = [line for line in done.stderr.splitlines() if line.startswith("bezga: error:")]
    assert len(errors) == 1, done.stderr
    for text in expected:
        assert text in errors[0], (text, done.stderr)
    return errors[0]


def test_a_deep_urdf_is_refused_before_the_parser_recurses(tmp_path):
    """10 000 fixed links after the tip overflowed kdl_parser's recursion: SIGSEGV, exit 139."""
    deep = kr6_with_links_after_the_tip(tmp_path / "deep.urdf", 10_000)
    run = run_file(tmp_path)
    run.write_text(
        run.read_text(encoding="utf-8").replace('preset = "paper-limited"', 'urdf = "deep.urdf"'), encoding="utf-8"
    )
    for command in (["survey", "--robot", str(deep), "--out", ""], ["plan", "run.toml"]):
        one_error_line(
            bezga_command(*command, cwd=tmp_path), "deep.urdf: the URDF has 10009 links, more than the limit of 1000"
        )
    done = subprocess.run(
        [sys.executable, "-c", f"import bezga; bezga.Robot.from_urdf({str(deep)!r})"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 1 and "ValueError" in done.stderr and "10009 links" in done.stderr, (
        done.returncode,
        done.stderr,
    )


def test_urdf_attribute_element_and_size_limits_are_checked_before_parsing(tmp_path):
    """One element with 200 000 attributes gave no answer in 180 s (tinyxml2 is quadratic)."""
    text = KR6_URDF.read_text(encoding="utf-8")
    wide = tmp_path / "wide.urdf"
    wide.write_text(
        text.replace(
            '<link name="base_link"', "<link " + " ".join(f'a{i}="1"' for i in range(200_000)) + ' name="base_link"', 1
        ),
        encoding="utf-8",
    )
    start = time.monotonic()
    with pytest.raises(
        ValueError, match=r"wide\.urdf:9: an element with more than 64 attributes, the limit for a URDF"
    ):
        bezga.Robot.from_urdf(wide)
    assert time.monotonic() - start < 5
    big = tmp_path / "big.urdf"
    with big.open("w", encoding="utf-8") as out:
        out.write(text.replace("<robot", "<!--" + " " * (17 << 20) + "-->\n<robot", 1))
    with pytest.raises(ValueError, match=r"big\.urdf: the file has \d+ bytes, more than the limit of 16777216"):
        bezga.Robot.from_urdf(big)


def test_a_urdf_that_is_a_fifo_or_a_device_is_refused(tmp_path):
    fifo = tmp_path / "robot.urdf"
    os.mkfifo(fifo)
    for path in (fifo, Path("/dev/zero")):
        done = subprocess.run(
            [sys.executable, "-c", f"import bezga; bezga.Robot.from_urdf({str(path)!r})"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert ("is a FIFO" if path == fifo else "is a character device") in done.stderr, done.stderr
        assert "ValueError" in done.stderr and "not a URDF file" in done.stderr, done.stderr


@pytest.mark.parametrize(
    "geometry, expected",
    [
        ('<cylinder length="nan" radius="0.1"/>', "link 'link_2'"),
        ('<box size="inf 0.1 0.1"/>', "link 'link_2'"),
        (
            '<cylinder length="-10" radius="0.1"/>',
            "link 'link_2': collision cylinder length must be finite, at least 0",
        ),
    ],
)
def test_bad_urdf_collision_shapes_are_refused_naming_the_link(tmp_path, geometry, expected):
    """NaN or inf shapes were dropped silently; a negative cylinder length became a long capsule."""
    text = KR6_URDF.read_text(encoding="utf-8")
    start = text.index('<link name="link_2">')
    at = text.index("<geometry>", start) + len("<geometry>")
    end = text.index("</geometry>", at)
    path = tmp_path / "shapes.urdf"
    path.write_text(text[:at] + geometry + text[end:], encoding="utf-8")
    with pytest.raises(ValueError, match=re.escape(expected)):
        bezga.Robot.from_urdf(path)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(max_velocity=[1e-200] * 6), "max_velocity[0]"),
        (dict(max_velocity=[1e-300] * 6), "max_velocity[0]"),
        (dict(max_tool_speed=1e-200), "max_tool_speed"),
        (dict(max_tool_speed=1e-300), "max_tool_speed"),
        (dict(max_velocity=[1e200] * 6, max_acceleration=[1e200] * 6), "max_velocity[0]"),
        (dict(max_velocity=[1e308] * 6, max_acceleration=[1e308] * 6), "max_velocity[0]"),
    ],
)
def test_limits_outside_the_exact_range_are_refused_not_stood_still(kwargs, field):
    """Such limits gave one sample of duration 0 at the start (the bounds under- or overflowed)."""
    robot = bezga.Robot.preset("paper-limited")
    q = np.linspace(0, 1, 20)[:, None] * np.full(6, 0.5)
    with pytest.raises(ValueError, match=re.escape(field) + r" must be between 1e-06 and 1e\+06"):
        bezga.time_parameterize(robot, q, **kwargs)
    edge = bezga.time_parameterize(robot, q, max_velocity=[1e-6] * 6, max_acceleration=[1e-6] * 6, rate=1e-4)
    assert len(edge.t) > 1 and edge.duration > 0


@pytest.mark.parametrize("angle", [1e7, 1e14, 1e18, -1e300])
def test_nearest_alternative_refuses_angles_beyond_the_exact_range(angle):
    """At 1e14 the result's pose was 8.5 mm from fk(q), at 1e18 1.7 m, and outside the limits."""
    robot = bezga.Robot.preset("paper-limited")
    with pytest.raises(ValueError, match=r"q\[0\] \(joint 1\) must be at most 1000000 rad in magnitude"):
        robot.nearest_alternative([angle, 0, 0, 0, 0, 0], np.zeros(6))
    q = np.array([999_999.5, 0.3, 0.3, 0.3, 0.3, 0.3])
    alternative = robot.nearest_alternative(q, np.zeros(6))
    assert robot.within_limits(alternative)
    np.testing.assert_allclose(robot.fk(alternative), robot.fk(q), atol=1e-9)


@pytest.mark.parametrize("far", [1e160, 1e300])
def test_a_box_beyond_the_coordinate_range_is_refused_naming_it(far):
    """A box 1e160 m away gave min_clearance 1.797e308 (the squared distance overflowed)."""
    with pytest.raises(ValueError, match=r"box: x min must be at most 1e\+06 m in magnitude, got 1e\+(160|300)"):
        bezga.Box((far, 0, 0), (far + 1, 1, 1))
    from bezga import _core
    from bezga.scenario import to_core_ga, to_core_scenario

    scene = to_core_scenario(bezga.Scenario())  # the core's own check, for C++ users and past the Python Box
    scene.obstacles = [_core.Box((far, 0, 0), (far + 1, 1, 1))]
    with pytest.raises(ValueError, match=r"scenario.obstacles\[0\]: x min must be at most 1e\+06 m in magnitude"):
        _core.Planner(bezga.Robot.preset("paper-limited")._core, scene, to_core_ga(bezga.GAConfig()))


def test_omp_num_threads_beyond_the_bound_is_refused_naming_it(tmp_path):
    """OMP_NUM_THREADS 1000-100 000 was used without the 1024 bound ga.threads has."""
    env = {**os.environ, "OMP_NUM_THREADS": "100000"}
    run_file(tmp_path)
    one_error_line(
        bezga_command("plan", "run.toml", cwd=tmp_path, env=env),
        "OMP_NUM_THREADS gives 100000 threads",
        "more than the limit of 1024",
    )
    assert not (tmp_path / "out").exists()
    code = textwrap.dedent("""
        import bezga
        try:
            bezga.Planner(bezga.Robot.preset("paper"), bezga.Scenario(), bezga.GAConfig(generations=1)).plan(order=2)
        except ValueError as e:
            print(e)
        """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=env)
    assert "OMP_NUM_THREADS gives 100000 threads, more than the limit of 1024" in done.stdout, (
        done.stdout,
        done.stderr,
    )


@pytest.mark.skipif(
    not hasattr(os, "geteuid") or os.geteuid() != 0,
    reason="RLIMIT_NPROC binds no root, and only root can drop to another user",
)
def test_threads_the_machine_cannot_start_name_the_setting():
    """Under a limit on processes, ga.threads = 1000 gave 'RuntimeError: Resource temporarily unavailable'."""
    code = textwrap.dedent("""
        import os, resource
        import bezga
        planner = bezga.Planner(bezga.Robot.preset("paper-limited"), bezga.Scenario(points=1000),
                                bezga.GAConfig(population=100, generations=3, threads=1000))
        os.setgid(65534)
        os.setuid(65534)
        resource.setrlimit(resource.RLIMIT_NPROC, (8, 8))
        try:
            planner.plan(order=2)
            print("planned")
        except ValueError as e:
            print("ValueError:", e)
        """)
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )
    assert "ValueError: ga.threads = 1000: the machine refused to start thread" in done.stdout, (
        done.stdout,
        done.stderr,
    )
    assert "set ga.threads to at most" in done.stdout, done.stdout


def test_batch_workers_the_machine_cannot_start_exit_2_naming_the_option(tmp_path, capsys, monkeypatch):
    """`bezga batch --workers 64` under a limit on processes: "can't start new thread", a traceback."""
    real_start = threading.Thread.start
    started = []

    def limited_start(thread):
        if thread.name.startswith("bezga-batch"):
            if len(started) >= 2:
                raise RuntimeError("can't start new thread")
            started.append(thread)
        real_start(thread)

    monkeypatch.setattr(threading.Thread, "start", limited_start)
    code = main(
        [
            "batch",
            str(queries_csv(tmp_path / "q.csv", n=8)),
            "--config",
            str(settings_file(tmp_path)),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            "8",
            "--quiet",
        ]
    )
    one_error(
        capsys,
        code,
        "--workers: 8 is more than this machine starts: it refused worker 3 (can't start new thread",
        "set --workers to at most 2",
    )
    code = main(
        [
            "batch",
            str(queries_csv(tmp_path / "q.csv")),
            "--config",
            str(settings_file(tmp_path)),
            "--out",
            str(tmp_path / "out2"),
            "--workers",
            str(10**20),
            "--quiet",
        ]
    )
    one_error(capsys, code, "--workers: must be an integer between 1 and 1024, got 100000000000000000000")


def test_batch_kernels_bound_their_openmp_team_whatever_omp_num_threads_says():
    """With OMP_NUM_THREADS=100000, an ik of 20 chunks of poses tried a team of 100 000 threads: SIGSEGV."""
    code = textwrap.dedent("""
        import hashlib
        import numpy as np
        import bezga
        robot = bezga.Robot.preset("paper-limited")
        q = np.tile(np.array([0.1, -0.3, 0.4, 0.2, 0.5, -0.1]), (20 * 8192, 1))
        solutions, valid = robot.ik(robot.fk(q))
        print(hashlib.sha256(np.ascontiguousarray(solutions).tobytes() + np.ascontiguousarray(valid).tobytes()).hexdigest())
        """)
    digests = []
    for threads in ("1", "100000"):
        done = subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            timeout=120,
            env={**os.environ, "OMP_NUM_THREADS": threads},
        )
        assert done.returncode == 0, (threads, done.returncode, done.stderr)
        digests.append(done.stdout.strip())
    assert digests[0] == digests[1] and len(digests[0]) == 64
