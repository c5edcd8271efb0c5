"""The atheris fuzz targets run briefly in CI: the run-file/robot-file parsers (fuzz/fuzz_config.py,
about 10 s), the MCAP log reader (fuzz/fuzz_log.py) and the batch journal (fuzz/fuzz_journal.py),
a few seconds each, from their seed corpora with a fixed seed, in a subprocess; any finding (an
undocumented exception, a crash, a hang, a memory blow-up) fails the test and prints the input.
Longer runs: docs/reliability.md.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("atheris", reason="atheris is in the test extra (Linux x86-64 wheels only)")

FUZZ = Path(__file__).resolve().parents[2] / "fuzz"
SECONDS = 10
SHORT = 5  # the log reader and the journal


def fuzz(
    tmp_path: Path, target: Path, *extra: str, corpus: str = "corpus", dictionary: str | None = "toml.dict"
) -> subprocess.CompletedProcess:
    new, findings = tmp_path / "new", tmp_path / "findings"
    new.mkdir()
    findings.mkdir()
    # New inputs go to the first folder (a temporary one); the checked-in corpus is only read.
    command = [
        sys.executable,
        str(target),
        str(new),
        str(FUZZ / corpus),
        *([f"-dict={FUZZ / dictionary}"] if dictionary else []),
        "-seed=1",
        "-timeout=10",
        "-rss_limit_mb=2048",
        f"-artifact_prefix={findings}/",
        *extra,
    ]
    return subprocess.run(command, capture_output=True, text=True, timeout=SECONDS + 120, cwd=tmp_path, check=False)


def finding_report(done: subprocess.CompletedProcess, tmp_path: Path) -> str:
    inputs = [f"{p.name}: {p.read_bytes()[:2000]!r}" for p in sorted((tmp_path / "findings").iterdir())]
    # atheris prints the uncaught exception on stdout, libFuzzer its report on stderr.
    return "\n".join([done.stdout[-4000:], done.stderr[-4000:], *inputs])


def test_config_parsers_fuzzed_for_ten_seconds(tmp_path):
    done = fuzz(tmp_path, FUZZ / "fuzz_config.py", f"-max_total_time={SECONDS}")
    assert done.returncode == 0, finding_report(done, tmp_path)
    assert "Done" in done.stderr, done.stderr[-2000:]
    runs = int(done.stderr.rpartition("Done ")[2].split()[0])
    assert runs >= 50, f"only {runs} inputs tried"  # it really mutated beyond the 7 corpus files (~200 exec/s idle)


@pytest.mark.parametrize("target, corpus", [("fuzz_log.py", "corpus-log"), ("fuzz_journal.py", "corpus-journal")])
def test_log_reader_and_journal_fuzzed_for_a_few_seconds(tmp_path, target, corpus):
    done = fuzz(tmp_path, FUZZ / target, f"-max_total_time={SHORT}", corpus=corpus, dictionary=None)
    assert done.returncode == 0, finding_report(done, tmp_path)
    assert "Done" in done.stderr, done.stderr[-2000:]
    runs = int(done.stderr.rpartition("Done ")[2].split()[0])
    assert runs >= 20, f"only {runs} inputs tried"


def test_the_harness_reports_a_finding(tmp_path):
    """A target that breaks the property on one corpus input fails the run: the check is not blind."""
    broken = tmp_path / "broken.py"
    source = (FUZZ / "fuzz_config.py").read_text(encoding="utf-8")
    # The same target, with load_config made to fail in an undocumented way on the seed run file.
    source = source.replace(
        "def test_one_input(data: bytes) -> None:\n",
        "def test_one_input(data: bytes) -> None:\n"
        "    if b'population = 100' in data:\n"
        "        raise KeyError('planted')\n",
        1,
    )
    assert "planted" in source
    broken.write_text(source, encoding="utf-8")
    done = fuzz(tmp_path, broken, "-runs=50")
    assert done.returncode != 0 and "KeyError: 'planted'" in done.stdout
    assert any((tmp_path / "findings").iterdir()), "no crash input written"
