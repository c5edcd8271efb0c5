"""The records of an MCAP file, read within the log budget: a damaged file or a decompression bomb is
a ValueError naming the file, never a crash or memory filled."""

from __future__ import annotations

import dataclasses
import io
import json
import zlib
from dataclasses import dataclass
from pathlib import Path

from ..files import printable, read_input
from . import format as _format

MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass
class Records:
    """What a log file holds, its messages still undecoded."""

    path: Path
    messages: dict[str, list[bytes]]  # topic -> JSON payloads, in log-time order, decoded on demand
    schemas: dict[str, str]  # topic -> schema name
    metadata: dict[str, dict[str, str]]

    def decode(self, topic: str, index: int, max_bytes: int):
        """Message ``index`` of ``topic`` as JSON, refused unread when longer than ``max_bytes``: what is
        then built from it bounds what its decoding may cost, so a small file of huge JSON is refused."""
        payload = self.messages[topic][index]
        if len(payload) > max_bytes:
            raise ValueError(
                f"{self.path}: a {topic} message of {len(payload):,} bytes, more than the {max_bytes:,} "
                f"that the log's own settings allow for it"
            )
        try:
            return json.loads(payload)
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"{self.path}: {topic} holds a message that is not JSON ({exc})") from None
        except RecursionError:
            raise ValueError(f"{self.path}: {topic} holds JSON nested too deeply to be a bezga log") from None


def read_records(path: Path) -> Records:
    """The records of the MCAP file ``path``, within LOG_BUDGET_BYTES of decompressed data.

    The file is read by hand over mcap's StreamReader with ``emit_chunks``: each chunk's declared
    uncompressed size is checked against what is left of the budget *before* it is decompressed,
    and decompression itself stops at the declared size, so a small file that unpacks to
    gigabytes (a decompression bomb) is refused instead of filling memory.
    """
    from mcap.records import Channel, Chunk, Message, Metadata, Schema
    from mcap.stream_reader import StreamReader

    budget_bytes = _format.LOG_BUDGET_BYTES
    data = read_input(path, max_bytes=budget_bytes, what="bezga log")  # FileNotFoundError passes through
    if not data.startswith(MCAP_MAGIC):
        raise ValueError(
            f"{path}: not an MCAP file (a bezga log starts with the MCAP magic bytes, this file "
            f"with {printable(repr(data[:8]))})"
        )
    stream = io.BytesIO(data)
    budget = [budget_bytes - len(data)]
    schemas_by_id: dict[int, str] = {}
    topics: dict[int, tuple[str, int]] = {}
    found: list[tuple[int, int, int, bytes]] = []  # (log_time, order, channel, data)
    metadata: dict[str, dict[str, str]] = {}

    def take(record) -> None:
        if isinstance(record, Schema):
            schemas_by_id[record.id] = record.name
        elif isinstance(record, Channel):
            topics[record.id] = (record.topic, record.schema_id)
        elif isinstance(record, Message):
            found.append((record.log_time, len(found), record.channel_id, record.data))
        elif isinstance(record, Metadata):
            metadata[record.name] = dict(record.metadata)

    try:
        reader = StreamReader(stream, emit_chunks=True, validate_crcs=True, record_size_limit=budget_bytes)
        for record in reader.records:
            if isinstance(record, Chunk):
                for inner in _chunk_records(record, budget, path, budget_bytes):
                    take(inner)
            else:
                take(record)
    except ValueError as exc:
        if str(exc).startswith(str(path)):  # ours: the budget
            raise
        raise _corrupt(path, stream, len(data), exc) from None
    except Exception as exc:  # noqa: BLE001 - mcap, zstandard and lz4 raise many kinds for a damaged file
        raise _corrupt(path, stream, len(data), exc) from None
    messages: dict[str, list[bytes]] = {}
    schemas: dict[str, str] = {}
    for _, _, channel_id, payload in sorted(found, key=lambda m: (m[0], m[1])):
        if channel_id not in topics:
            raise ValueError(
                f"{path}: truncated or corrupt MCAP file: a message on channel {channel_id}, "
                "which no channel record defines"
            )
        topic, schema_id = topics[channel_id]
        messages.setdefault(topic, []).append(payload)
        schemas[topic] = schemas_by_id.get(schema_id, "")
    return Records(path, messages, schemas, metadata)


def _chunk_records(chunk, budget: list[int], path: Path, budget_bytes: int) -> list:
    """The records inside one chunk, decompressed only if its declared size fits what is left of the budget."""
    from mcap.stream_reader import breakup_chunk

    size = chunk.uncompressed_size
    if size > budget[0]:
        raise ValueError(
            f"{path}: a chunk declares {size:,} bytes uncompressed, more than the {max(budget[0], 0):,} "
            f"left of the {budget_bytes:,}-byte budget for a bezga log (a decompression bomb or "
            "a log too large to read)"
        )
    budget[0] -= size
    if chunk.compression == "zstd":
        import zstandard

        with zstandard.ZstdDecompressor().stream_reader(io.BytesIO(chunk.data)) as unpack:
            raw = unpack.read(size + 1)  # never more than declared (+1 to see a lie)
    elif chunk.compression == "lz4":
        try:
            import lz4.frame
        except ImportError:
            raise ValueError("an lz4 chunk, and the lz4 package is not installed") from None

        raw = lz4.frame.LZ4FrameDecompressor().decompress(chunk.data, max_length=size + 1)
    elif chunk.compression == "":
        raw = chunk.data
    else:
        raise ValueError(f"unknown chunk compression {chunk.compression!r}")
    if len(raw) != size:
        raise ValueError(
            f"a chunk declares {size:,} bytes uncompressed but holds {'more' if len(raw) > size else len(raw)}"
        )
    if chunk.uncompressed_crc and zlib.crc32(raw) != chunk.uncompressed_crc:
        raise ValueError("a chunk's CRC does not match its data")
    return breakup_chunk(dataclasses.replace(chunk, compression="", data=raw), validate_crc=False)


def _corrupt(path: Path, stream, size: int, exc: BaseException) -> ValueError:
    detail = str(exc) or type(exc).__name__
    return ValueError(
        f"{path}: truncated or corrupt MCAP file (at byte {min(stream.tell(), size):,} of {size:,}: "
        f"{printable(detail)[:200]})"
    )
