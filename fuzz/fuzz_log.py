"""Coverage-guided fuzzing of the MCAP log reader (``bezga show`` and ``bezga plot`` inputs) with atheris.

Each input is written as ``run.mcap`` in a private folder and read by ``bezga.io.log.read_log_bundle``
and ``bezga.io.log.summarise_log``. The property: every input either reads, or raises ValueError
(or its subclasses) with a message naming the file; nothing else escapes, no decompression bomb
gets past the budget (libFuzzer's -rss_limit_mb), no hang (-timeout). A summary never holds a
control character (the terminal it is printed on is not the log's to drive), and a bundle that
reads has arrays of consistent shapes.

Seed corpus: fuzz/corpus-log (small real logs: zstd, lz4 and uncompressed chunks; with and without boxes).
Short run (tests/python/test_fuzz_config.py, in CI):
    python fuzz/fuzz_log.py NEW_DIR fuzz/corpus-log -max_total_time=10 -seed=1 -timeout=10 -rss_limit_mb=2048
Long run (docs/reliability.md):
    python fuzz/fuzz_log.py NEW_DIR fuzz/corpus-log -max_total_time=1200 -timeout=10 -rss_limit_mb=2048 -artifact_prefix=findings/
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import atheris

with atheris.instrument_imports(include=["bezga", "mcap"]):
    import bezga
    from bezga.io.log import read_log_bundle, summarise_log

FOLDER = Path(tempfile.mkdtemp(prefix="bezga-fuzz-log-"))
LOG = FOLDER / "run.mcap"


def check_error(exc: BaseException) -> None:
    if not isinstance(exc, ValueError):
        raise exc  # the finding
    message = str(exc)
    if str(LOG) not in message:
        raise AssertionError(f"the message does not name the file: {message!r}")


def test_one_input(data: bytes) -> None:
    LOG.write_bytes(data)
    try:
        bundle = read_log_bundle(LOG)
    except Exception as exc:  # noqa: BLE001 - sorted into documented and not by check_error
        check_error(exc)
        return
    r = bundle.result
    assert isinstance(bundle.robot, bezga.Robot) and isinstance(r, bezga.PlanResult)
    n = len(r.path)
    assert r.available.shape == (n, 4) and r.joint_angles.shape == (n, 6), (r.available.shape, r.joint_angles.shape)
    text = summarise_log(LOG)
    assert all(c.isprintable() for line in text.splitlines() for c in line), repr(text[:400])


def main() -> None:
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
