"""A tolerant, record-by-record scan of one MCAP file (crashed, truncated or damaged).

The MCAP summary (written only at a clean close) is not needed: schemas, channels and chunks are
taken from the data section in file order. A chunk is kept whole or not at all: a truncated
chunk (the writer was killed mid-write) ends the scan; a chunk whose CRC or compression does not
check out (a flipped bit) is dropped and the scan resynchronises on the next chunk record whose
CRC checks out, so everything intact on either side of the damage is kept. Record parsing and
chunk decoding are the ``mcap`` library's (``records``, ``stream_reader.breakup_chunk``).
"""

from __future__ import annotations

import mmap
import struct
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path

from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk

MAGIC = b"\x89MCAP0\r\n"
_U64 = struct.Struct("<Q")
_KNOWN = {int(op) for op in Opcode}
#: MCAP metadata record holding the bag's custom_data (written at the start of every file)
CUSTOM_DATA_RECORD = "shoe_floor_custom_data"
#: the MCAP header ``library`` prefix of this project's writer (bag/writer.py)
WRITER_LIBRARY = "shoe_floor_ros/"


@dataclass
class ChunkRef:
    """An intact chunk: where it is and what it holds (channel id -> message count)."""

    offset: int
    length: int
    start_ns: int
    end_ns: int
    counts: dict[int, int]


@dataclass
class McapScan:
    path: Path
    size: int = 0
    profile: str = ""
    library: str = ""
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    chunks: list[ChunkRef] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    #: a clean close: DataEnd, summary and footer present
    complete: bool = False
    #: what was dropped and why, one line each (empty: the file is intact)
    problems: list[str] = field(default_factory=list)
    #: first byte after the last intact data record (where a truncated tail starts)
    intact_end: int = 0

    @property
    def message_count(self) -> int:
        return sum(sum(c.counts.values()) for c in self.chunks)

    def topic_counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for c in self.chunks:
            for cid, n in c.counts.items():
                topic = self.channels[cid].topic if cid in self.channels else f"<channel {cid}>"
                out[topic] = out.get(topic, 0) + n
        return out

    def msgtype(self, channel_id: int) -> str | None:
        ch = self.channels.get(channel_id)
        sc = self.schemas.get(ch.schema_id) if ch is not None else None
        return sc.name if sc is not None else None


def _stream(data: bytes | memoryview) -> ReadDataStream:
    return ReadDataStream(BytesIO(data))


def _decode_chunk(buf: memoryview, pos: int, end: int) -> tuple[Chunk, list]:
    chunk = Chunk.read(_stream(buf[pos + 9:end]))
    return chunk, breakup_chunk(chunk, validate_crc=True)


def _resync(buf: memoryview, raw: mmap.mmap, start: int) -> int | None:
    """Offset of the next chunk record after ``start`` whose CRC checks out, else ``None``."""
    p = start
    size = len(buf)
    while True:
        p = raw.find(b"\x06", p)
        if p < 0 or p + 9 > size:
            return None
        length = _U64.unpack_from(buf, p + 1)[0]
        if 40 <= length <= size - p - 9:
            try:
                chunk = Chunk.read(_stream(buf[p + 9:p + 9 + length]))
                if chunk.uncompressed_crc != 0:
                    breakup_chunk(chunk, validate_crc=True)
                    return p
            except Exception:  # noqa: BLE001 - any parse failure: not a chunk here
                pass
        p += 1


def scan(path: str | Path) -> McapScan:
    """Scan ``path``; never raises for damaged content (see ``McapScan.problems``)."""
    res = McapScan(Path(path))
    try:
        with open(res.path, "rb") as fh:
            res.size = size = fh.seek(0, 2)
            if size == 0:
                res.problems.append("empty file (the recorder died before its first chunk)")
                return res
            with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as raw:
                buf = memoryview(raw)
                try:
                    _scan_records(res, buf, raw)
                finally:
                    buf.release()
    except OSError as exc:
        res.problems.append(f"cannot read: {exc.strerror or exc}")
    return res


def _scan_records(res: McapScan, buf: memoryview, raw: mmap.mmap) -> None:
    size = len(buf)
    if bytes(buf[:8]) != MAGIC:
        res.problems.append("not an MCAP file (bad magic)")
        return
    pos = res.intact_end = 8
    while pos < size:
        if size - pos < 9:
            res.problems.append(f"truncated record at byte {pos} ({size - pos} bytes) dropped")
            return
        op = buf[pos]
        length = _U64.unpack_from(buf, pos + 1)[0]
        end = pos + 9 + length
        if op not in _KNOWN or end > size:
            nxt = _resync(buf, raw, pos + 1)
            what = "truncated" if op in _KNOWN and nxt is None else "damaged"
            res.problems.append(f"{what} record at byte {pos} ({(nxt or size) - pos} bytes) dropped")
            if nxt is None:
                return
            pos = nxt
            continue
        content = buf[pos + 9:end]
        try:
            if op == Opcode.CHUNK:
                chunk, records = _decode_chunk(buf, pos, end)
                _add_chunk(res, pos, end - pos, chunk, records)
            elif op == Opcode.SCHEMA:
                sc = Schema.read(_stream(content))
                res.schemas[sc.id] = sc
            elif op == Opcode.CHANNEL:
                ch = Channel.read(_stream(content))
                res.channels[ch.id] = ch
            elif op == Opcode.HEADER:
                hs = _stream(content)
                res.profile = hs.read_prefixed_string()
                res.library = hs.read_prefixed_string()
            elif op == Opcode.METADATA:
                md = Metadata.read(_stream(content))
                res.metadata[md.name] = md.metadata
            elif op == Opcode.DATA_END:
                res.intact_end = end
                res.complete = _has_footer(buf)
                return
            elif op == Opcode.MESSAGE:
                res.problems.append(f"message outside a chunk at byte {pos} ignored")
        except Exception as exc:  # noqa: BLE001 - a damaged record, whatever the parser raised
            nxt = _resync(buf, raw, pos + 1)
            res.problems.append(f"damaged {Opcode(op).name.lower()} record at byte {pos} "
                                f"({(nxt or size) - pos} bytes) dropped ({exc})")
            if nxt is None:
                return
            pos = nxt
            continue
        pos = res.intact_end = end
    res.problems.append("no summary or footer (the writer did not close the file)")


def _has_footer(buf: memoryview) -> bool:
    return len(buf) >= 8 + 29 + 8 and bytes(buf[-8:]) == MAGIC and buf[-8 - 29] == Opcode.FOOTER


def _add_chunk(res: McapScan, offset: int, length: int, chunk: Chunk, records: list) -> None:
    counts: dict[int, int] = {}
    start, end = chunk.message_start_time, chunk.message_end_time
    times = [rec.log_time for rec in records if isinstance(rec, Message)]
    if times:  # from the CRC-checked messages, not the chunk header (outside the CRC)
        start, end = min(times), max(times)
    for rec in records:
        if isinstance(rec, Message):
            counts[rec.channel_id] = counts.get(rec.channel_id, 0) + 1
        elif isinstance(rec, Schema):
            res.schemas[rec.id] = rec
        elif isinstance(rec, Channel):
            res.channels[rec.id] = rec
    res.chunks.append(ChunkRef(offset, length, start, end, counts))


def fill_missing_channels(res: McapScan, topics: list[tuple[str, str]],
                          msgdef: Callable[[str], str]) -> list[int]:
    """Channels whose records were lost with a damaged chunk, rebuilt from the bag's topic list.

    Only for files of this project's writer, which numbers channels 1, 2, ... in the order of
    ``metadata.yaml`` ``topics_with_message_count`` in every file. ``topics`` = that list as
    (name, type); ``msgdef(type)`` gives a schema's text. Returns the channel ids filled in.
    """
    if not res.library.startswith(WRITER_LIBRARY):
        return []
    used = {cid for c in res.chunks for cid in c.counts}
    filled = []
    for cid in sorted(used - set(res.channels)):
        if not 0 < cid <= len(topics):
            continue
        name, msgtype = topics[cid - 1]
        if any(ch.topic == name for ch in res.channels.values()):
            continue
        sid = next((k for k, sc in res.schemas.items() if sc.name == msgtype), None)
        if sid is None:
            try:
                data = msgdef(msgtype).encode()
            except Exception:  # noqa: BLE001 - a type this installation does not know
                continue
            sid = max([*res.schemas, 0]) + 1
            res.schemas[sid] = Schema(id=sid, name=msgtype, encoding="ros2msg", data=data)
        res.channels[cid] = Channel(id=cid, topic=name, message_encoding="cdr",
                                    metadata={"offered_qos_profiles": "[]"}, schema_id=sid)
        filled.append(cid)
    if filled:
        res.problems.append(f"channels {filled} rebuilt from metadata.yaml (their records were "
                            "in a damaged chunk)")
    return filled


def chunk_messages(path: Path, ref: ChunkRef) -> list[Message]:
    """The messages of one intact chunk (as found by ``scan``), in file order."""
    with open(path, "rb") as fh:
        fh.seek(ref.offset)
        data = fh.read(ref.length)
    chunk = Chunk.read(_stream(memoryview(data)[9:]))
    return [r for r in breakup_chunk(chunk, validate_crc=True) if isinstance(r, Message)]


def iter_messages(res: McapScan) -> Iterator[Message]:
    """Every message of the intact chunks, chunk by chunk in file order."""
    for ref in res.chunks:
        yield from chunk_messages(res.path, ref)
